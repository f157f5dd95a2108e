# @package _global_
# No rotational mismatch (#16): the true vehicle's inertia, centre of mass and motors are the
# nominal model's; every other option here changes one of them (plant.mismatch:
# physics.params.RotationalMismatch).
