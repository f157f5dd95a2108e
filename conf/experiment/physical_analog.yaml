# @package _global_
# Paper Sec. IV-C, Figs. 6-7 (physical experiments), rebuilt on RotorPy: nominal MPC,
# GP-MPC and KNODE-MPC over the geometric controller, 15 runs (mocap-noise seeds 0-14) in
# each of four scenarios: the 0.5 m training circle, 0.3 m and 1.25 m circles at 0.5 m/s,
# and the 0.5 m circle at 0.3 m/s. One trained model per framework (model_seed).
#   python -m tasks.cascade -m +experiment=physical_analog
defaults:
  - override /hydra/launcher: joblib

study: physical_analog
progress: false
rrd: false
model_seed: 0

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
      scenario: training_circle,small_circle,large_circle,slow_circle
      model: cf_nominal,cf_gp,cf_knode
      seed: range(15)
