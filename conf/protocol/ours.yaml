# @package _global_
# This suite's default protocol (drag=linear_quadratic: velocity-proportional rotor drag, a
# physical model of the term the paper prints as a constant): nothing to change.
