# Leave one family out (#14): model=knode trained on the envelope data plus one flight along
# each trajectory family but the one the job flies (data.leave_out follows traj._target_), so
# every flight is along a shape the model never saw; compare model=knode_shapes, which saw it.
defaults:
  - knode_shapes
  - _self_
name: knode_lofo
data:
  leave_out: ${traj._target_}
display:
  label: "KNODE, envelope + other shapes"
  mpc_label: "KNODE-MPC, envelope + other shapes"
  colour: "tab:pink"
  differs: >-
    model=knode, trained on `data=envelope_shapes` without the flown family: the envelope
    data plus one 10 s flight along each of the other five trajectory families
