# @package _global_
# The yardstick of study rotorpy_shipped: the 12-state nominal MPC on RotorPy's two
# Crazyflies with their motors shortened to tau_m = 0.01 s (the rest of each file as
# shipped), on the same cells. The motor-aware MPC at the shipped lags is judged against it.
#   python -m tasks.closed_loop -m +experiment=rotorpy_shipped_reference
defaults:
  - override /plant: rotorpy   # (the sweep flies both; param_overrides is a RotorPy key)
  - override /mpc/motor: none
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_shipped_reference
progress: false
rrd: false
duration: 20.0  # s
plant:
  param_overrides:
    tau_m: 0.01   # s

meta:
  title: "RotorPy's Crazyflies with 10 ms motors, 12-state MPC"
  scope: "beyond"
  section: "rotorpy_shipped_reference"
  order: 105
  task: "closed_loop"
  baseline: "nominal"
  description: "The 12-state nominal MPC on RotorPy's Crazyflies with tau_m = 0.01 s: the yardstick of the shipped-lag study."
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
