# @package _global_
# Rotor drag size and sign: C_D,rotor = +0.1 m/s^2 (the centre has -0.1). The constant term
# has no physical source, so its range is a search range: both signs, up to the fuselage
# term's force at 1.75 m/s (0.0105 * 1.75^2 / 0.03 = 1.07 m/s^2).
drag:
  rotor_cd: 0.1         # m/s^2
