# @package _global_
# Paper Table I: KNODE-MPC with models trained on 1/16 ... 1 of every training flight;
# closed-loop DTW on circles of 3 and 4 m at 1 m/s (normalised by nominal MPC's in the
# report, from closed_loop_grid) and the training time. Radius varies slowest, so every
# model is trained once, by the r = 3 m job, and reused from the cache at r = 4 m.
#   python -m tasks.closed_loop -m +experiment=sample_complexity
defaults:
  - override /traj: circle
  - override /model: knode
  - override /hydra/launcher: joblib

study: sample_complexity
progress: false
rrd: false
speed: 1.0

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Table I: sample complexity of KNODE-MPC"
  scope: "paper"
  section: "sample_complexity"
  order: 50
  task: "closed_loop"
  baseline: "nominal"
  primary: "knode"
  description: "KNODE-MPC trained on fractions of the data; normalised by nominal MPC of closed_loop_grid."
  quick: ["seed=0", "model.data_fraction=0.0625,1.0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    _target_: hydra_plugins.knode_bench_sweeper.SkippingSweeper  # done jobs left out before launch
    params:
      radius: 3,4
      seed: 0,1,2
      model.data_fraction: 0.0625,0.125,0.25,0.5,1.0
