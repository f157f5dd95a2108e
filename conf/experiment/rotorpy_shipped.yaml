# @package _global_
# RotorPy's two Crazyflies as shipped, flown by the motor-aware nominal MPC: plant=rotorpy
# (Crazyflie 2.0, tau_m 0.072 s) and plant=rotorpy_brushless (Crazyflie 2.1 Brushless,
# 0.05 s), circle and lemniscate of 3 and 4 m at 0.5, 1.0 and 1.5 m/s. The yardstick beside
# it is study rotorpy_shipped_reference: the 12-state MPC on the same vehicles with
# tau_m = 0.01 s. Nominal MPC is seed-free.
#   python -m tasks.closed_loop -m +experiment=rotorpy_shipped
defaults:
  - override /plant: rotorpy   # (the sweep flies both; param_overrides is a RotorPy key)
  - override /mpc/motor: first_order
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_shipped
progress: false
rrd: false
duration: 20.0  # s

meta:
  title: "RotorPy's Crazyflies as shipped, motor-aware MPC"
  scope: "beyond"
  section: "rotorpy_shipped"
  order: 104
  task: "closed_loop"
  baseline: "nominal"
  description: "Motor-aware nominal MPC on RotorPy's crazyflie and crazyfliebrushless as shipped, against the 12-state MPC at tau_m = 0.01 s."
  quick: ["traj=circle", "radius=4", "speed=1.0", "duration=4.0"]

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
      plant: rotorpy,rotorpy_brushless
      traj: circle,lemniscate
      radius: 3.0,4.0
      speed: 0.5,1.0,1.5
      model: nominal
      seed: 0
