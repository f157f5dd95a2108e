# Lemniscate of Gerono (figure eight): x = R sin(phi), y = R sin(phi) cos(phi).
defaults:
  - traj_schema
  - _self_
_target_: knode_bench.trajectories.Lemniscate
