# The calibration's reference model (#15): a member of cf_knode's class (32 tanh units on top
# of the double integrator) fitted on clean data of the same plant: poses without mocap noise
# or latency, the lab's run conditions at their means without noise (no gusts or motor noise,
# a steady battery). Flown on the real (noisy, delayed) lab it bounds what learning can give.
# Its residual reads the state only, i.e. cf_knode's Delta_theta(x, u) with the command's
# weights held at zero: fitted on closed-loop nominal-MPC logs, a residual that reads the
# command learns a command effectiveness well below one (the training job's command_gain),
# and the MPC then over-commands (docs/physical_analog.md). Not a framework of the paper.
defaults:
  - cf_knode
  - _self_
name: knode_ref
architecture:
  inputs: [x, y, z, vx, vy, vz]
data:
  conditions: mean
  mocap:
    pos_noise_std: 0.0
    att_noise_std: 0.0
    latency_frames: 0
display:             # the report's label and colour (no effect on any result)
  label: "KNODE reference (clean data, state only)"
  mpc_label: "reference KNODE-MPC"
  colour: "tab:gray"
