# Motor-aware MPC: rotor speeds as states with a first-order lag (tau = vehicle.motor_tau *
# tau_scale, discretised exactly), commanded rotor speeds as inputs; a command delay (s, a
# multiple of the plant's sample time) handled by prediction (knode_bench/control/motor.py).
defaults:
  - first_order_schema
  - _self_
_target_: knode_bench.control.motor.FirstOrderMotor
