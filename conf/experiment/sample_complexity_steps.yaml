# @package _global_
# Table I beyond the paper: every fraction trained for the full data's gradient steps
# (model.budget=steps: data size alone changes), for the paper's recipe and for ours, beside
# the fixed-epoch Table I (sample_complexity; ours with fixed epochs here too). Strided
# pairs. Normalised by nominal MPC of closed_loop_grid.
#   python -m tasks.closed_loop -m +experiment=sample_complexity_steps
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /traj: circle
  - override /model: knode_paper
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: sample_complexity_steps
progress: false
rrd: false
speed: 1.0
model:
  subsample: strided  # every 1/f-th pair of each flight

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Table I with equal gradient steps (paper recipe and ours)"
  scope: "beyond"
  section: "sample_complexity"
  order: 80
  task: "closed_loop"
  baseline: "nominal"
  primary: "knode_paper"
  description: "KNODE-MPC trained on strided fractions of the data with the full data's gradient steps or epochs; normalised by nominal MPC of closed_loop_grid."
  quick: ["seed=0", "model.data_fraction=0.0625,1.0", "model=knode_paper"]   # make reproduce-quick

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
      model: knode_paper,knode
      model.budget: steps,epochs
      seed: 0,1,2
      model.data_fraction: 0.0625,0.125,0.25,0.5,1.0
