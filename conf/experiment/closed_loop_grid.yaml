# @package _global_
# Paper Fig. 4 (Sec. IV-B): nominal MPC, GP-MPC and KNODE-MPC tracking circles and
# lemniscates, r 2-7 m, 0.5-1.75 m/s, 3 seeds of each learned model.
#   python -m tasks.closed_loop -m +experiment=closed_loop_grid
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: closed_loop_grid
progress: false
rrd: false        # the report writes the side-by-side recording; single runs keep rrd=true

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Fig. 4: closed-loop tracking"
  scope: "paper"
  section: "closed_loop_grid"
  order: 30
  task: "closed_loop"
  baseline: "nominal"
  rival: "gp"
  primary: "knode"
  description: "DTW of each MPC's flight over nominal MPC's, on circles and lemniscates, r 2-7 m, 0.5-1.75 m/s."
  quick: ["seed=0", "radius=3,4", "speed=1.0"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # First key varies slowest. Model and seed vary fastest, so that the two workers' first
    # batches need different compiled controllers (one library per GP, one per network
    # architecture; ~10-30 s of gcc each with an empty code cache) and build them side by side
    # instead of one waiting on the other's compile lock. Results do not depend on the order.
    params:
      traj: circle,lemniscate
      radius: 2,3,4,5,6,7
      speed: 0.5,0.75,1.0,1.25,1.5,1.75
      model: nominal,gp,knode,knode_paper
      seed: 0,1,2
    # Nominal MPC on the simulated plant trains nothing and draws nothing at random, so its
    # flights are the same for every seed (tests/test_seed_free.py): it runs for seed 0
    # only, and the report takes its one value per cell, as it does for several.
    seed_free: [model=nominal]
