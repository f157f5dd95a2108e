# Multi-step open-loop prediction of recorded flights (the nano-drone benchmark's protocol):
#   python -m tasks.multistep plant=nanodrone model=physics_rates_held
defaults:
  - multistep_schema
  - vehicle: crazyflie_brushless
  - plant: nanodrone
  - model: hold
  - _self_

task: multistep
seed: 0          # the bootstrap's generator
horizon: 50      # samples (0.5 s at 100 Hz)
bootstrap: 1000  # block-bootstrap resamples (test flights x blocks of 50 start points)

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
