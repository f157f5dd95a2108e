# A reference candidate (study physical_reference): cf_knode_ref's clean data and class, its
# residual reading position and velocity (the command's weights held at zero: fitted on
# closed-loop nominal-MPC logs, a residual that reads the command learns a command
# effectiveness well below one, the training job's command_gain; docs/physical_analog.md).
defaults:
  - cf_knode_ref
  - _self_
name: knode_ref_state
architecture:
  inputs: [x, y, z, vx, vy, vz]
display:             # the report's label and colour (no effect on any result)
  label: "KNODE reference candidate (clean data, state)"
  mpc_label: "reference candidate KNODE-MPC, state"
  colour: "silver"
