# KNODE with an angular part (#16): model=knode's velocity residual plus the angular-rate
# derivatives, reading the velocity, the body rates and the input, so that it can represent
# a rotational mismatch (inertia, centre of mass, motor spread: conf/rotational/), which the
# velocity-only model cannot. Trained on data=envelope like model=knode, 30 epochs.
defaults:
  - knode_schema
  - /data@data: envelope
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_rot
architecture:
  inputs: [vx, vy, vz, p, q, r, thrust, mx, my, mz]
  outputs: [vx, vy, vz, p, q, r]
  hidden: [64, 16]
  activation: tanh
training:
  epochs: ${oc.select:train_epochs,30}  # +train_epochs=N: N epochs (quick runs)
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, angular"
  mpc_label: "KNODE-MPC, angular"
  colour: "tab:olive"
  recipe: "variant"
  differs: >-
    model=knode plus the angular-rate derivatives as outputs, with the body rates and the
    input [thrust, moments] as inputs (paper: all 16 of [x, u] into all 12)
