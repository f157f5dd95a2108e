# Climb along a helix: c(phi) = [R cos phi, R sin phi, height + R tan(g) phi]; vertical
# speed = speed * sin(g), exact (traj.climb_deg, deg; negative: descent). Defaults: the
# class signature (knode_bench/trajectories/spatial.py), through helix_schema.
defaults:
  - helix_schema
  - _self_
