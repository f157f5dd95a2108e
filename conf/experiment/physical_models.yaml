# @package _global_
# The learned models of the physical-experiment analog (Sec. IV-A), trained on RotorPy
# flight logs; run one after the other so that the second reuses the first's dataset.
#   python -m tasks.train -m +experiment=physical_models
defaults:
  - override /plant: rotorpy_se3
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: physical_models
progress: false

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Training the physical-analog models"
  scope: "paper"
  section: "training"
  order: 60
  task: "train"
  description: "KNODE (state and command; velocity only), GP and the clean-data reference KNODE of the physical-experiment analog, 3 training seeds each, trained on RotorPy flight logs in the calibrated lab."
  quick: ["seed=0"]   # make reproduce-quick: each model once (KNODE on the epochs of conf/quick.yaml)

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    params:            # three training seeds each (physical_analog flies each five times)
      model: cf_knode,cf_knode_vel,cf_gp,cf_knode_ref
      seed: 0,1,2
