# @package _global_
# Cross-plant transfer at RotorPy's shipped motor lag (tau_m = 0.072 s), with the motor-aware
# MPC: study cross_plant's cells and models, without its shortened motors (its rows, at
# tau_m = 0.03 s with the 12-state MPC, stay in their own study). model=knode_sim is trained
# on our simulated plant; model=knode_rotorpy on RotorPy as shipped (its training flights
# flown by the motor-aware nominal MPC, which holds the vehicle at this lag).
#   python -m tasks.closed_loop -m +experiment=cross_plant_shipped
defaults:
  - override /plant: rotorpy
  - override /mpc/motor: first_order
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: cross_plant_shipped
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s

meta:
  title: "Cross-plant transfer at RotorPy's shipped motor lag, motor-aware MPC"
  scope: "beyond"
  section: "cross_plant_shipped"
  order: 107
  task: "closed_loop"
  baseline: "nominal"
  rival: "knode_rotorpy"  # trained on RotorPy as shipped
  primary: "knode_sim"    # trained on plant=sim_drag
  description: "Improvement over motor-aware nominal MPC on RotorPy as shipped of a KNODE trained on our simulated plant against one trained on RotorPy."
  quick: ["seed=0", "traj=circle", "speed=1.0", "duration=6.0", "model=nominal,knode_sim"]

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
      traj: circle,lemniscate
      speed: 0.5,1.5
      model: nominal,knode_sim,knode_rotorpy
      seed: 0,1,2
    seed_free: [model=nominal]
