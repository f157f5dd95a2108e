# model=knode's network on planar circles (the recommended variant before #14): the residual
# sees only the world-frame velocity and adds to the velocity derivatives; trained on the
# paper's circles plus full laps at 1 and 1.5 m/s (data=extended). It never sees a vertical
# velocity, so it extrapolates on every family with vertical motion (docs/findings.md).
defaults:
  - knode_schema
  - /data@data: extended
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_extended
architecture:
  inputs: [vx, vy, vz]
  outputs: [vx, vy, vz]
  hidden: [64, 16]
  activation: tanh
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, planar circles"
  mpc_label: "KNODE-MPC, planar circles"
  colour: "tab:orange"
  recipe: "variant"  # ours: the report's variants table, with how it differs
  differs: >-
    inputs: world-frame velocity only (paper: all 16 of [x, u]); outputs: the velocity
    derivatives only (paper: all 12); data: `data=extended`, the paper's two 8 s circles plus
    14 s flights on a 2 m circle at 1 m/s and a 3 m circle at 1.5 m/s (more than a lap each:
    every heading, and a speed inside the test grid)
