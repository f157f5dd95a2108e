# @package _global_
# The learned models of the paper studies, 3 seeds each (trained afresh; later studies
# reuse them from the model cache).   python -m tasks.train -m +experiment=train_models
# One job per model: a KNODE's three seeds train together as one vectorised ensemble
# (each member equals its lone training: tests/training/test_ensemble.py), the GP's in turn.
defaults:
  - /protocol: paper   # the paper's protocol first (conf/protocol/paper.yaml)
  - override /hydra/launcher: joblib
  - override /hydra/sweeper: skipping   # done jobs left out before launch

study: train_models
progress: false
seeds: [0, 1, 2]

meta:                 # study metadata: the pipeline and the report read it (in no hash)
  title: "Training the simulation models (3 seeds each)"
  scope: "paper"
  section: "training"
  order: 10
  task: "train"
  description: "KNODE (ours and the paper's recipe) and the GP, trained once per seed; later studies reuse them from the model cache."
  quick: ["seeds=[0]"]   # make reproduce-quick

hydra:
  sweep:
    dir: ${study_root}/${study}
    subdir: ${dirname:${hydra.job.override_dirname}}
  job:
    config:
      override_dirname:
        exclude_keys: [experiment, study_root, progress]
  sweeper:
    # Longest jobs first (the paper recipe's three seeds, then KNODE's, then the GP's), so
    # that the two workers end together instead of one finishing a long training alone.
    # The order changes no result: each job trains its own models into the cache.
    params:
      model: knode_paper,knode,gp
