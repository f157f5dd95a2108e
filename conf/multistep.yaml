# Multi-step open-loop prediction of recorded flights (the nano-drone benchmark's protocol):
#   python -m tasks.multistep plant=nanodrone model=physics_rates_held
# or of a simulated flight, the same protocol (nominal MPC along traj, logged at 100 Hz):
#   python -m tasks.multistep plant=sim_drag vehicle=crazyflie model=physics traj=lemniscate
defaults:
  - multistep_schema
  - vehicle: crazyflie_brushless
  - plant: nanodrone
  - model: hold
  - drag: linear_quadratic   # a simulated plant's drag (real flights: unused)
  - traj: circle             # a simulated plant's flight (real flights: unused)
  - mpc: rti
  - _self_

task: multistep
seed: 0          # the bootstrap's generator
horizon: 50      # samples (0.5 s at 100 Hz)
bootstrap: 1000  # block-bootstrap resamples (test flights x blocks of 50 start points)
radius: 4.0      # m    (a simulated flight)
speed: 1.0       # m/s
duration: 20.0   # s
log_dt: 0.01     # s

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
