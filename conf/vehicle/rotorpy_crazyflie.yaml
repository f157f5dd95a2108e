# RotorPy's Crazyflie 2.0 (rotorpy.vehicles.crazyflie_params, RotorPy 3.0.0) as the 12-D
# MPC's nominal vehicle: the numbers where it differs from ours (conf/vehicle/crazyflie.yaml):
# its x rotor layout (rotors at (+-0.0304, +-0.0304) m, i.e. 0.0430 m from the centre,
# instead of Eq. 3's + at 0.046 m) and its yaw-moment coefficient k_m (10x our k_drag). Mass,
# inertia, thrust coefficient and rotor limits are the same numbers in both. plant=rotorpy
# selects it, so the MPC's allocation and input bounds are RotorPy's and what is left between
# model and plant is aerodynamics and the motors' lag.
defaults:
  - crazyflie
  - _self_
arm_length: 0.04300    # m, sqrt(2) * 0.03040559 (RotorPy's rotor_pos)
k_drag: 7.8e-10        # N*m/(rad/s)^2, RotorPy's k_m (gamma = 0.0339 m)
rotor_layout: x
