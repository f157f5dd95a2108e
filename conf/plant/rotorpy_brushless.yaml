# RotorPy's Crazyflie 2.1 Brushless (rotorpy.vehicles.crazyfliebrushless_params: tau_m 0.05 s,
# heavier, 3100 rad/s top speed) flown directly by the MPC, as plant=rotorpy flies the
# Crazyflie 2.0: RotorPy's allocation, first-order motors and aerodynamics, RK4 every 2 ms.
defaults:
  - rotorpy_motors_schema
  - override /vehicle@_global_.vehicle: rotorpy_crazyflie_brushless   # the MPC's vehicle: the same file's numbers
  - _self_
_target_: knode_bench.plants.rotorpy_motors.RotorPyMotorPlant
name: rotorpy_brushless
vehicle_file: crazyfliebrushless
aero: true
sample_dt: 0.002   # s
param_overrides: {}
