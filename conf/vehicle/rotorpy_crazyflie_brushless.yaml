# RotorPy's Crazyflie 2.1 Brushless (rotorpy.vehicles.crazyfliebrushless_params, RotorPy 3.0.0)
# as the MPC's nominal vehicle: plant=rotorpy_brushless selects it. Units on every constant.
# Its x rotor layout and rotor positions are RotorPy's Crazyflie 2.0's (0.0430 m from the
# centre), its yaw-moment coefficient k_m too; mass, inertia, thrust coefficient, top speed
# and motor time constant are the brushless file's.
defaults:
  - rotorpy_crazyflie
  - _self_
mass: 0.044            # kg
Jxx: 3.3e-5            # kg*m^2
Jyy: 3.6e-5            # kg*m^2
Jzz: 5.9e-5            # kg*m^2
k_thrust: 4.052e-8     # N/(rad/s)^2, RotorPy's k_eta
rotor_speed_max: 3100.0  # rad/s (thrust/weight 3.6)
motor_tau: 0.05        # s, RotorPy's tau_m
