# The paper's KNODE recipe (Sec. III-D, IV-A) on the real flights: its architecture (all
# states and inputs in, all state derivatives out, 64-16 tanh), optimizer and batch (500),
# on the nominal rigid body (mixer thrust and torques, quaternion state), u = [thrust,
# moments] from the rotor speeds. It trains for the simulation recipe's number of gradient
# steps (3 200: 200 epochs of 16 batches), not 200 epochs of these flights' ~80 000 pairs:
# 20 epochs of their 160 batches.
defaults:
  - knode_schema
  - /data@data: nanodrone
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_real_paper
base: {_target_: knode_bench.models.physical.QuaternionNominalModel, hold_rates: false}
architecture:
  inputs: [x, y, z, vx, vy, vz, qx, qy, qz, qw, p, q, r, thrust, mx, my, mz]
  outputs: [x, y, z, vx, vy, vz, qx, qy, qz, qw, p, q, r]
  hidden: [64, 16]
  activation: tanh
training:
  epochs: ${oc.select:train_epochs,20}  # 3 200 gradient steps, as in simulation
  batch_size: 500
display:
  label: "KNODE, paper recipe (same gradient steps)"
  colour: "tab:purple"
  recipe: "paper"
