defaults:
  - traj_schema
  - _self_
_target_: knode_bench.trajectories.Circle
