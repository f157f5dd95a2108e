# @package _global_
# Rotational mismatch (#16): the centre of mass 2 mm ahead of the rotors' centre (a battery or a
# deck mounted off-centre): hover thrust then pitches the vehicle.
plant:
  mismatch:
    _target_: knode_bench.physics.params.RotationalMismatch
    com_x: 0.002   # m
