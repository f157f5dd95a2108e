# @package _global_
# MPC weights: unit weights on the 12-D state and the inputs (and P = Q), the closest
# analogue here of the authors' public Online-KNODE-MPC code, which puts unit weights on a
# quaternion state and uses ipopt: an analogue, not their controller. Closed loop only.
mpc:
  weights:
    pos: [1.0, 1.0, 1.0]        # 1/m^2
    vel: [1.0, 1.0, 1.0]        # 1/(m/s)^2
    euler: [1.0, 1.0, 1.0]      # 1/rad^2
    rates: [1.0, 1.0, 1.0]      # 1/(rad/s)^2
    thrust: 1.0                 # 1/N^2
    moments: [1.0, 1.0, 1.0]    # 1/(N*m)^2
    terminal_scale: 1.0
