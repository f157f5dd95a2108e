# KNODE of the physical experiments (Sec. IV-A): one hidden layer of 32 tanh units on top of
# the translational nominal model; as the paper's, the residual Delta_theta(x, u) reads the
# state and the command (position, velocity and the 3-D acceleration command, as cf_gp) and
# adds to the velocity derivative. model=cf_knode_vel reads the velocity only (an ablation:
# on circles the command is nearly a rotated copy of the velocity; docs/physical_analog.md).
defaults:
  - knode_schema
  - /data@data: crazyflie
  - _self_
_target_: knode_bench.training.build.knode_model
name: knode
seed: ${oc.select:model_seed,${seed}}  # one model for all noise seeds in the cascade tasks
base:
  _target_: knode_bench.models.TranslationalModel
architecture:
  inputs: [x, y, z, vx, vy, vz, ax, ay, az]
  outputs: [vx, vy, vz]
  hidden: [32]
  activation: tanh
training:
  epochs: ${oc.select:train_epochs,100}  # +train_epochs=N: N epochs (quick runs)
  batch_size: 500
display:             # the report's label and colour (no effect on any result)
  label: "KNODE"
  mpc_label: "KNODE-MPC"
  colour: "tab:red"
