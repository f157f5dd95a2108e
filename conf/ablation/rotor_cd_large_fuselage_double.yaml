# @package _global_
# Second stage (a 2 x 2 factorial with base, rotor_cd_large and fuselage_double): the two
# plant factors of the screening that can be crossed, both at their other level:
# C_D,rotor = -0.5 m/s^2 (rotor_cd_large.yaml) and C_D = 0.021 kg/m (fuselage_double.yaml).
# (The drag form is not crossed: the linear form has no C_D,rotor.)
drag:
  rotor_cd: -0.5        # m/s^2
  fuselage_cd: 0.021    # kg/m
