# @package _global_
# Paper Sec. IV-C, Figs. 6-7 (physical experiments), rebuilt on RotorPy in the calibrated lab
# (plant/lab=crazyflie): nominal MPC, GP-MPC and KNODE-MPC (and the velocity-only KNODE, an
# ablation, and the clean-data reference KNODE of the calibration) over the geometric
# controller, 15 runs (seeds 0-14: mocap noise and run conditions) in each of four scenarios: the 0.5 m training
# circle, 0.3 m and 1.25 m circles at 0.5 m/s, and the 0.5 m circle at 0.3 m/s. Three trained
# models per learned framework (model_seed), five runs each.
#   python -m tasks.cascade -m +experiment=physical_analog
defaults:
  - override /hydra/launcher: joblib_batched   # short jobs: 4 per dispatch
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: physical_analog
progress: false
rrd: false
# the learned models' training seed cycles through the three that physical_models trains:
# run seeds 0, 3, 6, 9, 12 fly model seed 0, and so on (five runs of each model per cell)
model_seed: ${mod:${seed},3}

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Figs. 6-7: physical-experiment analog"
  scope: "paper"
  section: "physical_analog"
  order: 70
  task: "cascade"
  baseline: "cf_nominal"
  rival: "cf_gp"
  primary: "cf_knode"
  training: "training_circle"   # the scenario the models were trained on
  reference: "cf_knode_ref"     # the calibration's clean-data reference (reports/calibration.py)
  description: "MPC over RotorPy's SE(3) controller in the calibrated lab, 15 run seeds per scenario, 3 training seeds."
  # make reproduce-quick; its MPCs uncompiled (CasADi VM): 6 short flights cost less than 3 builds
  quick: ["mpc.solver.jit=false", "seed=0", "duration=8", "scenario=training_circle,large_circle"]

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:           # first key varies slowest; model fastest (see closed_loop_grid)
      scenario: training_circle,small_circle,large_circle,slow_circle
      seed: range(15)
      model: cf_nominal,cf_gp,cf_knode,cf_knode_vel,cf_knode_ref
