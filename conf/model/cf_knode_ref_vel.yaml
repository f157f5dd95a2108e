# A reference candidate (study physical_reference): cf_knode_ref's clean data and class, its
# residual reading the velocity only (as cf_knode_vel on the noisy data).
defaults:
  - cf_knode_ref
  - _self_
name: knode_ref_vel
architecture:
  inputs: [vx, vy, vz]
display:             # the report's label and colour (no effect on any result)
  label: "KNODE reference candidate (clean data, velocity)"
  mpc_label: "reference candidate KNODE-MPC, velocity"
  colour: "darkgray"
