# The calibration's reference model (#15): a member of cf_knode's class (32 tanh units on top
# of the double integrator) fitted on clean data of the same plant: poses without mocap noise
# or latency, the lab's run conditions at their means without noise (no gusts or motor noise,
# a steady battery). Flown on the real (noisy, delayed) lab it bounds what learning can give.
# Its residual reads the height only, i.e. cf_knode's Delta_theta(x, u) with every other
# input's weights held at zero: on the flown circles (z near 1 m) a near-constant force, the
# lab's fixed trim bias, motor spread and room airflow. It is the best in planar DTW of the
# clean-data candidates that study physical_reference flies (conf/model/cf_knode_ref_*.yaml,
# which read more of the state; the report computes whether it still is). Not a framework
# of the paper.
defaults:
  - cf_knode
  - _self_
name: knode_ref
architecture:
  inputs: [z]
data:
  conditions: mean
  mocap:
    pos_noise_std: 0.0
    att_noise_std: 0.0
    latency_frames: 0
display:             # the report's label and colour (no effect on any result)
  label: "KNODE reference (clean data, height only)"
  mpc_label: "reference KNODE-MPC"
  colour: "tab:gray"
