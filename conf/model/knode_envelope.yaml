# Our velocity-only KNODE (model=knode's network) trained on data=envelope: random smooth 3-D
# paths over the grids' flight envelope (#14), instead of circles. No study runs it yet.
defaults:
  - knode_schema
  - /data@data: envelope
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_envelope
architecture:
  inputs: [vx, vy, vz]
  outputs: [vx, vy, vz]
  hidden: [64, 16]
  activation: tanh
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, envelope data"
  mpc_label: "KNODE-MPC, envelope data"
  colour: "tab:orange"
  recipe: "variant"  # ours: the report's variants table, with how it differs
  differs: >-
    inputs: world-frame velocity only (paper: all 16 of [x, u]); outputs: the velocity
    derivatives only (paper: all 12); data: `data=envelope`, 12 random smooth closed 3-D
    paths of 10 s (2-7 m, 0.5-1.75 m/s, slopes up to 30 deg), no evaluation family
