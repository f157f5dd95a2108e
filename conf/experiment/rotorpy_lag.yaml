# @package _global_
# The MPC on RotorPy's Crazyflie against the motors' time constant tau_m, from 0.01 s to
# 0.12 s (RotorPy's file: 0.072 s; the MPC steps every 50 ms): the 12-state MPC (its model
# has no motor dynamics, mpc/motor=none) against the motor-aware one (rotor speeds as states,
# mpc/motor=first_order) with its tau matched to the plant's (the plant's tau_m follows
# vehicle.motor_tau). Nominal MPC and KNODE-MPC trained on RotorPy as shipped
# (model=knode_rotorpy, one trained model for every tau_m: judged at lags it was not trained
# at). Circle and lemniscate, 4 m, at 0.5, 1.0 and 1.5 m/s, 20 s; a flight that flips or
# leaves the reference by more than the divergence bound is recorded as diverged.
#   python -m tasks.closed_loop -m +experiment=rotorpy_lag
defaults:
  - override /plant: rotorpy
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_lag
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s
plant:
  param_overrides:
    tau_m: ${vehicle.motor_tau}   # s: the plant's lag is the swept one, the MPC's matched

meta:
  title: "The MPC on RotorPy against the motor time constant"
  scope: "beyond"
  section: "cross_plant_lag"
  order: 101
  task: "closed_loop"
  measures_divergence: true   # the report counts its diverged flights per cell (Failures: one line)
  baseline: "nominal"
  description: "12-state and motor-aware MPC (nominal and KNODE) on RotorPy for motor time constants from 0.01 s to 0.12 s."
  quick: ["vehicle.motor_tau=0.03,0.072", "traj=circle", "speed=1.0", "model=nominal", "duration=4.0"]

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
      vehicle.motor_tau: 0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09,0.10,0.11,0.12
      mpc/motor: none,first_order
      model: nominal,knode_rotorpy
      traj: circle,lemniscate
      speed: 0.5,1.0,1.5
      seed: 0
    cell_keys: [traj, speed, vehicle.motor_tau, mpc/motor]
