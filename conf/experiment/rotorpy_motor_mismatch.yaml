# @package _global_
# A mismatched motor model: the motor-aware MPC with its tau at 0.5x, 1x and 2x RotorPy's
# tau_m (mpc.motor.tau_scale), at tau_m = 0.03 s and RotorPy's 0.072 s; nominal MPC and
# KNODE-MPC trained on RotorPy as shipped (seeds 0-2). Each mismatched flight's RMSE over the
# matched flight's in the same cell (and seed), divergences counted.
#   python -m tasks.closed_loop -m +experiment=rotorpy_motor_mismatch
defaults:
  - override /plant: rotorpy
  - override /mpc/motor: first_order
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_motor_mismatch
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s
plant:
  param_overrides:
    tau_m: ${vehicle.motor_tau}   # s; the MPC's tau: vehicle.motor_tau * mpc.motor.tau_scale

meta:
  title: "Motor-aware MPC with a mismatched motor time constant"
  scope: "beyond"
  section: "motor_mismatch"
  order: 103
  task: "closed_loop"
  measures_divergence: true   # the report counts its diverged flights per cell (Failures: one line)
  baseline: "nominal"
  description: "The motor-aware MPC's RMSE with its tau at 0.5x and 2x RotorPy's over its RMSE with the matched tau."
  quick: ["vehicle.motor_tau=0.072", "mpc.motor.tau_scale=0.5,1.0", "traj=circle", "speed=1.0", "model=nominal", "duration=4.0"]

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
      mpc.motor.tau_scale: 0.5,1.0,2.0
      model: nominal,knode_rotorpy
      traj: circle,lemniscate
      speed: 0.5,1.0,1.5
      seed: 0,1,2
    seed_free: [model=nominal]
    cell_keys: [traj, speed, vehicle.motor_tau, mpc.motor.tau_scale]
