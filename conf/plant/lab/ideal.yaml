# No lab effects: RotorPy's Crazyflie as it is, the on-board controller on the true state,
# no radio delay (the physical analog before the calibrated lab; plant/lab=ideal).
defaults:
  - lab_schema
  - _self_
_target_: knode_bench.plants.lab.Lab
name: ideal
