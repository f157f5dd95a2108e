# The physical experiments' KNODE with the velocity as its only inputs (an ablation of
# cf_knode's Delta_theta(x, u); this suite's earlier physical KNODE, as model=knode in
# simulation): everything else is cf_knode's.
defaults:
  - cf_knode
  - _self_
name: knode_vel
architecture:
  inputs: [vx, vy, vz]
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, velocity only"
  mpc_label: "KNODE-MPC, velocity only"
  colour: "tab:orange"
