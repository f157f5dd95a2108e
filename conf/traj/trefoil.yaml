# A three-lobed path between the radii R/3 and R with a vertical wave (the trefoil knot,
# its height scaled to traj.dz, m): z = height - dz sin(3 phi); default: the class
# signature (knode_bench/trajectories/spatial.py).
defaults:
  - trefoil_schema
  - _self_
