# @package _global_
# The learned models of the paper studies, 3 seeds each (trained afresh; later studies
# reuse them from the model cache).   python -m tasks.train -m +experiment=train_models
defaults:
  - override /hydra/launcher: joblib

study: train_models
progress: false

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
      seed: 0,1,2
      model: knode,gp,knode_paper
