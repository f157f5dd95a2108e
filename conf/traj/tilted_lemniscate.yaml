# The lemniscate of Gerono in a plane tilted about the y axis: z = height + R sin(a) sin phi.
# Key traj.tilt_deg (deg); default: the class signature (knode_bench/trajectories/spatial.py).
defaults:
  - tilted_lemniscate_schema
  - _self_
