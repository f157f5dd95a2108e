# @package _global_
# Paper Table I: KNODE-MPC with the paper's recipe trained on 1/16 ... 1 of every training
# flight; closed-loop DTW on circles of 3 and 4 m at 1 m/s (normalised by nominal MPC's in
# the report, from closed_loop_grid) and the training time. The fraction is every 1/f-th
# one-step pair of each flight, trained for the full data's epochs: the paper's training
# time grows with the fraction, as fixed epochs do (the other draws and the equal-steps
# budget: sample_complexity_steps, sample_complexity_draws). Radius varies slowest, so
# every model is trained once, by the r = 3 m job, and reused from the cache at r = 4 m.
#   python -m tasks.closed_loop -m +experiment=sample_complexity
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /traj: circle
  - override /model: knode_paper
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: sample_complexity
progress: false
rrd: false
speed: 1.0
model:
  subsample: strided  # every 1/f-th pair of each flight
  budget: epochs      # the full data's epochs

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Table I: sample complexity of KNODE-MPC (the paper's recipe)"
  scope: "paper"
  section: "sample_complexity"
  order: 50
  task: "closed_loop"
  baseline: "nominal"
  primary: "knode_paper"
  description: "KNODE-MPC (paper recipe) trained on fractions of the data (strided pairs, fixed epochs); normalised by nominal MPC of closed_loop_grid."
  quick: ["seed=0", "model.data_fraction=0.0625,1.0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:
      radius: 3,4
      seed: 0,1,2
      model.data_fraction: 0.0625,0.125,0.25,0.5,1.0
