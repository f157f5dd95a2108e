# Training data: python -m tasks.generate_data   (data=paper | extended)
defaults:
  - generate_data_schema
  - vehicle: crazyflie
  - drag: linear_quadratic
  - plant: sim_drag
  - data: paper
  - _self_

task: generate_data
seed: 0

hydra:
  job:
    chdir: false
  run:
    dir: outputs/${task}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${task}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
