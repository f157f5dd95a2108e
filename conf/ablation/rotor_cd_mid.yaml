# @package _global_
# Rotor drag size: C_D,rotor = -0.3 m/s^2, between the centre's -0.1 and rotor_cd_large's
# -0.5 (the search range of rotor_cd_pos.yaml).
drag:
  rotor_cd: -0.3        # m/s^2
