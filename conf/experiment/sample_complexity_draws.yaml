# @package _global_
# Table I beyond the paper: how the fraction is drawn (model.subsample: random pairs,
# seeded; prefix: the first fraction of each flight, mostly its take-off ramp for small
# fractions), the paper's recipe with fixed epochs, beside the strided Table I
# (sample_complexity). Normalised by nominal MPC of closed_loop_grid.
#   python -m tasks.closed_loop -m +experiment=sample_complexity_draws
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /traj: circle
  - override /model: knode_paper
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: sample_complexity_draws
progress: false
rrd: false
speed: 1.0
model:
  budget: epochs      # the full data's epochs

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Table I with other draws of the fraction (paper recipe)"
  scope: "beyond"
  section: "sample_complexity"
  order: 81
  task: "closed_loop"
  baseline: "nominal"
  primary: "knode_paper"
  description: "KNODE-MPC (paper recipe) trained on random or leading fractions of each flight, fixed epochs; normalised by nominal MPC of closed_loop_grid."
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
      model.subsample: random,prefix
      seed: 0,1,2
      model.data_fraction: 0.0625,0.125,0.25,0.5,1.0
