# Between the two: the paper's [x, u] input and training flights, but the residual only
# feeds the velocity derivatives (where the drag acts).
defaults:
  - knode_schema
  - /data@data: paper
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_xu
architecture:
  inputs: [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, thrust, mx, my, mz]
  outputs: [vx, vy, vz]
  hidden: [64, 16]
  activation: tanh
training:
  # 8000 samples (make bench compares a 10x longer run); +train_epochs=N: N epochs (quick runs)
  epochs: ${oc.select:train_epochs,200}
  batch_size: 500
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, [x, u] to velocity"
  mpc_label: "KNODE-MPC, [x, u] to velocity"
  colour: "tab:green"
  recipe: "variant"  # ours: the report's variants table, with how it differs
  differs: >-
    outputs: the velocity derivatives only (paper: all 12); inputs and data as the paper's
