# @package _global_
# Rotor drag size: C_D,rotor = -0.5 m/s^2, half of the fuselage term's force at 1.75 m/s
# (the search range of rotor_cd_pos.yaml).
drag:
  rotor_cd: -0.5        # m/s^2
