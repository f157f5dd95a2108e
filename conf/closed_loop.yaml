# Closed-loop tracking: python -m tasks.closed_loop model=nominal traj=lemniscate radius=5
defaults:
  - closed_loop_schema
  - vehicle: crazyflie
  - drag: linear_quadratic
  - plant: sim_drag
  - model: nominal
  - traj: circle
  - mpc: rti
  - event: null   # event=payload | wind | motor_loss: the plant changes in flight
  - _self_

task: closed_loop
seed: 0
radius: 4.0      # m
speed: 1.0       # m/s
duration: 20.0   # s

hydra:
  job:
    chdir: false
  callbacks:
    sweep_summary:
      _target_: knode_bench.experiments.callbacks.SweepSummary
  run:
    dir: outputs/${task}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${task}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
