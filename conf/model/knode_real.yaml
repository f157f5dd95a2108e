# Our KNODE for real flights: the rates-held rigid body (the best physics row: mixer thrust,
# body rates held) plus a residual on the accelerations only (v-dot and omega-dot) from
# velocity, attitude, body rates and inputs (no absolute position), trained with a
# multi-step loss (training/multistep_loss.py: H = 20 samples, 0.2 s; H = 10 predicted
# worse at h = 50, and H = 50 from the initial weights diverged), 4 epochs of 80 batches
# of 1 000 windows (320 gradient steps; each rolls out 20 RK4 steps).
defaults:
  - knode_schema
  - /data@data: nanodrone
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode_real
base: {_target_: knode_bench.models.physical.QuaternionNominalModel, hold_rates: true}
architecture:
  inputs: [vx, vy, vz, qx, qy, qz, qw, p, q, r, thrust, mx, my, mz]
  outputs: [vx, vy, vz, p, q, r]
  hidden: [64, 64]
  activation: tanh
loss: {_target_: knode_bench.training.multistep_loss.MultiStepLoss, horizon: 20, stride: 1}
training:
  epochs: ${oc.select:train_epochs,4}
  batch_size: 1000
display:
  label: "KNODE, our variant: rates-held physics + acceleration residual, multi-step loss"
  colour: "tab:red"
  recipe: "variant"
