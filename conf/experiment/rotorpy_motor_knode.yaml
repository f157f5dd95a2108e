# @package _global_
# Motor-aware against 12-state KNODE-MPC on RotorPy's Crazyflie: at RotorPy's tau_m = 0.072 s
# (where the 12-state MPC loses the vehicle) and at 0.03 s (where both fly); nominal MPC and
# KNODE-MPC trained on RotorPy as shipped (model=knode_rotorpy, seeds 0-2), circle and
# lemniscate of 4 m at 0.5, 1.0 and 1.5 m/s. Improvements with 95 % intervals over cells and
# seeds.
#   python -m tasks.closed_loop -m +experiment=rotorpy_motor_knode
defaults:
  - override /plant: rotorpy
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_motor_knode
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s
plant:
  param_overrides:
    tau_m: ${vehicle.motor_tau}   # s

meta:
  title: "Motor-aware against 12-state KNODE-MPC on RotorPy"
  scope: "beyond"
  section: "motor_knode"
  order: 102
  task: "closed_loop"
  measures_divergence: true   # the report counts its diverged flights per cell (Failures: one line)
  baseline: "nominal"
  primary: "knode_rotorpy"
  description: "Motor-aware KNODE-MPC against motor-aware nominal MPC and against 12-state KNODE-MPC on RotorPy at tau_m = 0.072 s and 0.03 s."
  quick: ["vehicle.motor_tau=0.072", "traj=circle", "speed=1.0", "seed=0", "duration=4.0", "model=nominal,knode_rotorpy"]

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
      vehicle.motor_tau: 0.03,0.072
      mpc/motor: none,first_order
      model: nominal,knode_rotorpy,knode_rotorpy_rotors
      traj: circle,lemniscate
      speed: 0.5,1.0,1.5
      seed: 0,1,2
    seed_free: [model=nominal]
    cell_keys: [traj, speed, vehicle.motor_tau, mpc/motor]
