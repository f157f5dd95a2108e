# data=envelope plus one 10 s training flight along each trajectory family but the one whose
# _target_ is `leave_out` ("none": all six): the leave-one-family-out models of #14
# (model=knode_lofo, knode_shapes) measure how much seeing a shape helps. Each shape flies at
# its own size and speed, 4.5 m and 1.25 m/s, which no evaluation cell uses (grids: 2-7 m,
# 0.5-1.75 m/s in steps that skip both).
defaults:
  - envelope
  - /traj@shapes.circle: circle
  - /traj@shapes.lemniscate: lemniscate
  - /traj@shapes.helix: helix
  - /traj@shapes.wavy_circle: wavy_circle
  - /traj@shapes.tilted_lemniscate: tilted_lemniscate
  - /traj@shapes.trefoil: trefoil
  - _self_
shapes:
  circle: {radius: 4.5, speed: 1.25}
  lemniscate: {radius: 4.5, speed: 1.25}
  helix: {radius: 4.5, speed: 1.25}
  wavy_circle: {radius: 4.5, speed: 1.25}
  tilted_lemniscate: {radius: 4.5, speed: 1.25}
  trefoil: {radius: 4.5, speed: 1.25}
leave_out: none
