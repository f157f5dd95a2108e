# RotorPy's Crazyflie 2.0 (rotorpy.vehicles.crazyflie_params) flown directly by the 12-D MPC
# (#15, cross-plant): the MPC's [thrust, moments] become motor-speed commands through
# RotorPy's own allocation (x layout, its k_m), RotorPy's first-order motors (tau_m) and
# aerodynamics (rotor drag, induced inflow) on, RK4 every 2 ms (plants/rotorpy_motors.py).
# A plant nobody here wrote: tasks.closed_loop, tasks.open_loop and the simulated training
# data fly it like plant=sim_drag. The cascade's RotorPy (with its on-board SE(3)
# controller) is plant=rotorpy_se3.
defaults:
  - rotorpy_motors_schema
  - override /vehicle@_global_.vehicle: rotorpy_crazyflie   # the MPC's vehicle: RotorPy's numbers (x layout, k_m)
  - _self_
_target_: knode_bench.plants.rotorpy_motors.RotorPyMotorPlant
name: rotorpy
aero: true
sample_dt: 0.002   # s (paper Sec. IV-A: 2 ms samples)
param_overrides: {}  # entries of RotorPy's quad_params (e.g. +plant.param_overrides.tau_m=0.03)
