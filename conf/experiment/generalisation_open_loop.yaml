# @package _global_
# Generalisation, open loop: the closed-loop study's grid (generalisation.yaml), each
# learned model predicting nominal MPC's recorded flight (DTW over nominal's prediction).
#   python -m tasks.open_loop -m +experiment=generalisation_open_loop
defaults:
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: generalisation_open_loop
progress: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Generalisation: every model on every trajectory family (open loop)"
  scope: "beyond"
  section: "generalisation_open_loop"
  order: 96
  task: "open_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode"
  description: "Open-loop DTW and RMSE over nominal's prediction on six trajectory families, four with vertical motion, under two drags."
  quick: ["seed=0", "traj=circle,helix", "radius=3", "speed=1.0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:           # see generalisation.yaml
      drag: linear_quadratic,paper_closest
      traj: circle,lemniscate,helix,wavy_circle,tilted_lemniscate,trefoil
      radius: 3,6
      speed: 0.5,1.0,1.75
      model: gp,knode,knode_paper
      seed: 0,1,2
