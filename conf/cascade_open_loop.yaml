# Open-loop prediction on cascade flight logs (RotorPy flights, or your logs with plant=recorded):
#   python -m tasks.cascade_open_loop model=cf_knode scenario=large_circle
defaults:
  - cascade_open_loop_schema
  - vehicle: crazyflie
  - plant: rotorpy_se3
  - mocap: vicon
  - model: cf_knode
  - traj: circle
  - mpc: cascade
  - scenario: training_circle
  - _self_

task: cascade_open_loop
seed: 0          # noise seed of the flight (mocap noise)
duration: 20.0   # s
window: 0.5      # s between re-initialisations from the logged state (null: one prediction)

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
