# Open-loop prediction: python -m tasks.open_loop model=knode traj=lemniscate radius=5 speed=1.25
defaults:
  - open_loop_schema
  - vehicle: crazyflie
  - drag: linear_quadratic
  - plant: sim_drag
  - model: knode
  - traj: circle
  - mpc: rti
  - _self_

task: open_loop
seed: 0
radius: 4.0      # m
speed: 1.0       # m/s
duration: 20.0   # s of recorded flight (nominal MPC on the plant)
window: 1.0      # s between re-initialisations from the true state (null: one prediction)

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
