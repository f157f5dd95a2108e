# Crazyflie 2.1 Brushless, as the nano-drone system-identification benchmark models it
# (Busetto et al. 2026; the dataset's README). Units on every constant.
# Conventions: the benchmark's `arm` (0.0353 m) is the lever per axis of its mixer; our
# arm_length is centre to rotor, so arm_length = 0.0353 m * sqrt 2. Its motor numbering and
# spin signs are the Crazyflie firmware's (rotor_layout: x_crazyflie).
# Jzz = 3.2347e-6 < Jxx is the benchmark's value; RotorPy's own crazyfliebrushless file has
# Izz = 5.9e-5 (k_eta 4.05e-8, tau_m 0.05 s, omega_max 3100 rad/s).
defaults:
  - vehicle_schema
  - _self_
_target_: knode_bench.physics.params.VehicleParams
mass: 0.045               # kg
Jxx: 2.3951e-5            # kg*m^2
Jyy: 2.3951e-5            # kg*m^2
Jzz: 3.2347e-6            # kg*m^2 (the benchmark's)
arm_length: 0.04992179    # m, = 0.0353 m lever per axis * sqrt 2
k_thrust: 3.72e-8         # N/(rad/s)^2
k_drag: 7.74e-12          # N*m/(rad/s)^2 (the benchmark's Kc; gamma = 2.08e-4 m)
rotor_speed_min: 0.0      # rad/s
rotor_speed_max: 2436.0   # rad/s (thrust-to-weight 2: 4 k w^2 = 2 m g)
gravity: 9.81             # m/s^2
rotor_layout: x_crazyflie
