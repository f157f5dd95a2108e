# GP of the physical experiments (Sec. IV-A): the simulation's kernel (ConstantKernel x RBF
# on the whole [x, u]), 80 equally spaced points of the training flights.
defaults:
  - gp_schema
  - /data@data: crazyflie
  - _self_
_target_: knode_bench.training.build.gp_model
name: gp
seed: ${oc.select:model_seed,${seed}}  # one model for all noise seeds in the cascade tasks
base:
  _target_: knode_bench.models.TranslationalModel
inputs: [x, y, z, vx, vy, vz, ax, ay, az]
outputs: [vx, vy, vz]
n_points: 80
restarts: 2
ard: false
display:             # the report's label and colour (no effect on any result)
  label: "GP"
  mpc_label: "GP-MPC"
  colour: "tab:blue"
