# @package _global_
# Cross-plant transfer: the 12-D MPC flown directly on RotorPy's Crazyflie
# (plant=rotorpy: RotorPy's allocation, first-order motors and aerodynamics; a plant nobody
# here wrote). model=knode_sim is model=knode trained on our simulated plant (plant=sim_drag:
# the model every other study flies); model=knode is the same recipe trained on RotorPy (its
# data spec flies the task's plant). How much of the improvement over nominal MPC survives
# the transfer = knode_sim's improvement against knode's, cell by cell.
# RotorPy's motor time constant tau_m = 0.072 s is longer than the MPC's 50 ms step, and
# nominal MPC, whose model has no motor dynamics, loses the vehicle within seconds with it
# (study rotorpy_lag sweeps tau_m for nominal MPC; the report prints where it holds). This
# study therefore flies RotorPy with tau_m = 0.03 s, the rest of RotorPy's file unchanged.
#   python -m tasks.closed_loop -m +experiment=cross_plant
defaults:
  - override /plant: rotorpy
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: cross_plant
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s
plant:
  param_overrides:
    tau_m: 0.03   # s, RotorPy's motor time constant (file: 0.072; see rotorpy_lag)

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Cross-plant transfer: models trained on our simulation, flown on RotorPy"
  scope: "beyond"
  section: "cross_plant"
  order: 100
  task: "closed_loop"
  baseline: "nominal"
  rival: "knode"        # trained on RotorPy
  primary: "knode_sim"  # trained on plant=sim_drag
  description: "Improvement over nominal MPC on RotorPy of a KNODE trained on our simulated plant against one trained on RotorPy."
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
      model: nominal,knode_sim,knode
      seed: 0,1,2
    seed_free: [model=nominal]
