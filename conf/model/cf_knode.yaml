# KNODE of the physical experiments (Sec. IV-A): one hidden layer of 32 tanh units on top of
# the translational nominal model; the residual reads the velocity and adds to the velocity
# derivative (as model=knode in simulation). Reading the acceleration command too
# (model.architecture.inputs=[vx,vy,vz,ax,ay,az]) fits the logs better but flies worse:
# on circles the command is nearly a rotated copy of the velocity, and the fit trades one
# for the other (docs/physical_analog.md).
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
  inputs: [vx, vy, vz]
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
