# Train a learned model: python -m tasks.train model=knode   (or model=gp, knode_paper, ...)
defaults:
  - train_schema
  - vehicle: crazyflie
  - drag: linear_quadratic
  - plant: sim_drag
  - model: knode
  - _self_

task: train
seed: 0

hydra:
  job:
    chdir: false
  run:
    dir: outputs/${task}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${task}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
  callbacks:
    sweep_summary:
      _target_: knode_bench.experiments.callbacks.SweepSummary
