# The cascade's set-point plant (plants.rotorpy, interface "setpoint"): plant=rotorpy_se3.
# RotorPy's Crazyflie 2.0 (rotorpy.vehicles.crazyflie_params) with its aerodynamics on, flown
# by RotorPy's SE(3) geometric controller at 490 Hz (5 inner periods per mocap frame).
# The vehicle carries its motion-capture markers: 32 g (paper Sec. IV-A), while the
# on-board controller keeps the file's 30 g. The lab (plant/lab=crazyflie: trim bias, thrust
# spread and battery, wind, motor noise, radio delay, on-board estimate; conf/plant/lab/)
# adds what a real lab has; plant/lab=ideal flies RotorPy as it is.
defaults:
  - rotorpy_schema
  - lab: crazyflie
  - _self_
_target_: knode_bench.plants.rotorpy.RotorPyPlant
name: rotorpy_se3
inner_rate_hz: 490.0
aero: true
param_overrides:
  mass: 0.032   # kg (RotorPy file: 0.030)
