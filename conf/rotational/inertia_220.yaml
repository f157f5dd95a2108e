# @package _global_
# Rotational mismatch (#16): the true inertia 2.2x the nominal's (3.15e-5 kg m^2, near RotorPy's Crazyflie Brushless, 3.3e-5, against the paper's 1.43e-5; RotorPy's Crazyflie 2.0 file has the paper's).
plant:
  mismatch:
    _target_: knode_bench.physics.params.RotationalMismatch
    inertia_scale: 2.2   # 1
