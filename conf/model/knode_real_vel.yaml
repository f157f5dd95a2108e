# Our KNODE for real flights without its angular part: the rates-held rigid body plus a
# residual on v-dot only (the body rates stay held, as in the rates-held physics), same
# inputs, loss and budget as knode_real: what the angular residual is worth.
defaults:
  - knode_schema
  - /data@data: nanodrone
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_real_vel
base: {_target_: knode_bench.models.physical.QuaternionNominalModel, hold_rates: true}
architecture:
  inputs: [vx, vy, vz, qx, qy, qz, qw, p, q, r, thrust, mx, my, mz]
  outputs: [vx, vy, vz]
  hidden: [64, 64]
  activation: tanh
loss: {_target_: knode_bench.training.multistep_loss.MultiStepLoss, horizon: 20, stride: 1}
training:
  epochs: ${oc.select:train_epochs,4}
  batch_size: 1000
display:
  label: "KNODE, our variant, velocity residual only (body rates held)"
  colour: "tab:orange"
  recipe: "variant"
