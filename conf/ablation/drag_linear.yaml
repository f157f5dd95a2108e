# @package _global_
# Rotor drag form: this suite's velocity-proportional rotor drag (drag=linear_quadratic, the
# grids' plant) instead of the constant term the paper prints.
drag:
  rotor_form: linear
  rotor_k: 0.0075       # kg/s   (as conf/drag/linear_quadratic.yaml)
  rotor_cd: 0.0         # m/s^2  (unused by the linear form)
