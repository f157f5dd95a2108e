# @package _global_
# The learned models of the physical-experiment analog (Sec. IV-A), trained on RotorPy
# flight logs, two at a time (one per core; a dataset is generated once, by whichever job
# needs it first, while the others wait for it: knode_bench.training.data).
#   python -m tasks.train -m +experiment=physical_models
defaults:
  - override /plant: rotorpy_se3
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: physical_models
progress: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Training the physical-analog models"
  scope: "paper"
  section: "training"
  order: 60
  task: "train"
  description: "KNODE (state and command; velocity only), GP and the clean-data reference KNODE (and its candidates) of the physical-experiment analog, 3 training seeds each, trained on RotorPy flight logs in the calibrated lab."
  quick: ["seed=0"]   # make reproduce-quick: each model once (KNODE on the epochs of conf/quick.yaml)

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # three training seeds each (physical_analog flies each five times); the seed varies
    # slowest, so the first two jobs (cf_knode, cf_knode_ref) generate the noisy and the
    # clean dataset side by side
    params:
      seed: 0,1,2
      model: cf_knode,cf_knode_ref,cf_knode_vel,cf_gp,cf_knode_ref_state,cf_knode_ref_vel
