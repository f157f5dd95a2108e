# @package _global_
# Rotational mismatch (#16): motor 0 gives 94 % of its commanded thrust and drag torque (motor
# spread, a worn propeller): the vehicle pitches and yaws against the command.
plant:
  mismatch:
    _target_: knode_bench.physics.params.RotationalMismatch
    motor_gains: [0.94, 1.0, 1.0, 1.0]   # 1
