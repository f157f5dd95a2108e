# @package _global_
# Rotational mismatch (#16): the true inertia 2.2x the nominal's (RotorPy's Crazyflie, 3.14e-5 kg m^2, against the paper's 1.43e-5).
plant:
  mismatch:
    _target_: knode_bench.physics.params.RotationalMismatch
    inertia_scale: 2.2   # 1
