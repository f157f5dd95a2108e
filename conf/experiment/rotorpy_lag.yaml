# @package _global_
# Nominal MPC on RotorPy's Crazyflie against the motors' time constant: RotorPy's file
# has tau_m = 0.072 s, longer than the MPC's 50 ms step; the MPC's model has no motor
# dynamics. One circle (4 m, 1 m/s, 20 s) per tau_m; a flight that flips or leaves the
# reference by more than the divergence bound is recorded as diverged.
#   python -m tasks.closed_loop -m +experiment=rotorpy_lag
defaults:
  - override /plant: rotorpy
  - override /hydra/launcher: joblib_batched
  - override /hydra/sweeper: skipping

study: rotorpy_lag
progress: false
rrd: false
radius: 4.0     # m
speed: 1.0      # m/s
duration: 20.0  # s

meta:
  title: "Nominal MPC on RotorPy against the motor time constant"
  scope: "beyond"
  section: "cross_plant_lag"
  order: 101
  task: "closed_loop"
  baseline: "nominal"
  description: "Nominal MPC's tracking on RotorPy for motor time constants up to RotorPy's 0.072 s."
  quick: ["+plant.param_overrides.tau_m=0.03,0.072", "duration=4.0"]

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:
      +plant.param_overrides.tau_m: 0.01,0.02,0.03,0.04,0.05,0.06,0.072
      model: nominal
      seed: 0
