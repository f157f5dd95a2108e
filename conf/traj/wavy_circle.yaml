# A circle whose height changes along the path: z = height + dz sin(waves * phi).
# Keys traj.dz (m), traj.waves; defaults: the class signature (knode_bench/trajectories/spatial.py).
defaults:
  - wavy_circle_schema
  - _self_
