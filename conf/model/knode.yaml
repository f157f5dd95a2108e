# KNODE, the recommended variant (#14): the residual sees only the world-frame velocity and adds
# to the velocity derivatives; trained on data=envelope, random smooth closed 3-D paths over the
# grids' flight envelope that follow no evaluation family. 30 epochs, not 100: the envelope
# data holds ~3x the pairs of data=extended, and a closed-loop check on every family found no
# loss from the shorter training (docs/findings.md). The paper's own recipe is model=knode_paper;
# the same network on the planar circles is model=knode_extended.
defaults:
  - knode_schema
  - /data@data: envelope
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode
architecture:
  inputs: [vx, vy, vz]
  outputs: [vx, vy, vz]
  hidden: [64, 16]
  activation: tanh
training:
  epochs: ${oc.select:train_epochs,30}  # +train_epochs=N: N epochs (quick runs)
display:             # the report's label and colour (no effect on any result)
  label: "KNODE"
  mpc_label: "KNODE-MPC"
  colour: "tab:red"
  recipe: "variant"  # ours: the report's variants table, with how it differs
  differs: >-
    inputs: world-frame velocity only (paper: all 16 of [x, u]); outputs: the velocity
    derivatives only (paper: all 12); data: `data=envelope`, 12 random smooth closed 3-D
    paths of 10 s (2-7 m, 0.5-1.75 m/s, slopes up to 30 deg; no evaluation family) instead of
    two 8 s circles; 30 epochs (paper recipe: 200)
