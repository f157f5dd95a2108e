# @package _global_
# Generalisation, closed loop: every model on every trajectory family, the paper's two
# and the four with vertical motion (conf/traj/), at 2 radii x 3 speeds x 3 seeds, under our
# default drag and under the paper protocol's (drag=paper_closest, conf/protocol/paper.yaml).
# The models are the grids' (each trained on its YAML's data spec: knode on data=envelope,
# random 3-D paths that follow no evaluation family; gp and knode_paper on the paper's planar
# circles, so every vertical family is outside their data); each run records out_of_envelope
# (docs/design.md, Metrics). The report gives a heat map per family and a "where to trust
# each model" table.   python -m tasks.closed_loop -m +experiment=generalisation
defaults:
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: generalisation
progress: false
rrd: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Generalisation: every model on every trajectory family (closed loop)"
  scope: "beyond"
  section: "generalisation"
  order: 95
  task: "closed_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode"
  description: "Closed-loop DTW and RMSE over nominal MPC's on six trajectory families, four with vertical motion, under two drags."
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
    # the drag varies slowest (each drag's models are trained once, by its first jobs, or
    # reused: paper_closest's from train_models, linear_quadratic's from the gap analysis's
    # drag_linear level); model and seed fastest (see closed_loop_grid)
    params:
      drag: linear_quadratic,paper_closest
      traj: circle,lemniscate,helix,wavy_circle,tilted_lemniscate,trefoil
      radius: 3,6
      speed: 0.5,1.0,1.75
      model: nominal,gp,knode,knode_paper
      seed: 0,1,2
    # Nominal MPC on the simulated plant trains nothing and draws nothing at random, so its
    # flights are the same for every seed (tests/test_seed_free.py): it runs for seed 0
    # only, and the report takes its one value per cell, as it does for several.
    seed_free: [model=nominal]
