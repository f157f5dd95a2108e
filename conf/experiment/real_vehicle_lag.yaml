# @package _global_
# The real vehicle's motor lag, in simulation: the Crazyflie 2.1 Brushless of the real flights
# (vehicle=crazyflie_brushless) on our drag plant with first-order motors at the lag fitted to
# its recorded flights (vehicle.motor_tau, vehicle.motor_delay: the median tau and the delay
# of the per-flight command -> rotor-speed fits, REPORT.md "Real flights"), flown by the
# 12-state MPC and by the motor-aware one (its tau and delay the vehicle's). Nominal MPC,
# circle and lemniscate of 4 m at 0.5, 1.0 and 1.5 m/s.
#   python -m tasks.closed_loop -m +experiment=real_vehicle_lag
defaults:
  - override /vehicle: crazyflie_brushless
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: real_vehicle_lag
progress: false
rrd: false
radius: 4.0     # m
duration: 20.0  # s
plant:
  motor_tau: ${vehicle.motor_tau}       # s, the fitted lag
  motor_delay: ${vehicle.motor_delay}   # s, the fitted delay (not the importer's imu_lag)

meta:
  title: "The real vehicle's motor lag: 12-state against motor-aware MPC"
  scope: "beyond"
  section: "real_vehicle_lag"
  order: 106
  task: "closed_loop"
  measures_divergence: true   # the report counts its diverged flights per cell (Failures: one line)
  baseline: "nominal"
  description: "12-state and motor-aware nominal MPC on our drag plant with the real Crazyflie's fitted motor lag and delay."
  quick: ["traj=circle", "speed=1.0", "duration=4.0"]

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
      mpc/motor: none,first_order
      traj: circle,lemniscate
      speed: 0.5,1.0,1.5
      model: nominal
      seed: 0
