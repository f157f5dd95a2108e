# model=knode trained on data=envelope_shapes with every family's flight: the envelope data
# plus one flight along each of the six trajectory families (#14's leave-one-family-out
# study; model=knode_lofo leaves out the family it is flown on).
defaults:
  - knode
  - override /data@data: envelope_shapes
  - _self_
name: knode_shapes
display:
  label: "KNODE, envelope + all shapes"
  mpc_label: "KNODE-MPC, envelope + all shapes"
  colour: "tab:brown"
  differs: >-
    model=knode, trained on `data=envelope_shapes`: the envelope data plus one 10 s flight
    along each of the six trajectory families (4.5 m, 1.25 m/s)
