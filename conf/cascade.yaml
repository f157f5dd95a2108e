# Physical-experiment analog (Sec. IV-A/C): MPC over the SE(3) controller on RotorPy's Crazyflie.
#   python -m tasks.cascade model=cf_knode scenario=large_circle seed=3
defaults:
  - cascade_schema
  - vehicle: crazyflie
  - plant: rotorpy_se3
  - mocap: vicon
  - model: cf_nominal
  - traj: circle
  - mpc: cascade
  - scenario: training_circle
  - _self_

task: cascade
seed: 0          # noise seed of the flight (mocap noise)
duration: 20.0   # s
rrd: true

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
