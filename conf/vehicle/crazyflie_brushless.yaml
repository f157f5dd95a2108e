# Crazyflie 2.1 Brushless, as the nano-drone system-identification benchmark models it
# (Busetto et al. 2026; the dataset's README). Units on every constant.
# Conventions: the benchmark's `arm` (0.0353 m) is the lever per axis of its mixer; our
# arm_length is centre to rotor, so arm_length = 0.0353 m * sqrt 2. Its motor numbering and
# spin signs are the Crazyflie firmware's (rotor_layout: x_crazyflie).
# Jzz: the benchmark's 3.2347e-6 (< Jxx) or RotorPy's crazyfliebrushless Izz = 5.9e-5
# (k_eta 4.05e-8, tau_m 0.05 s, omega_max 3100 rad/s), decided by fit to the flights: the
# mixer's yaw torque against Jzz omega_dot_z + (Jyy - Jxx) p q fits better with RotorPy's
# (z-axis R^2 per flight about -0.01 against -0.1 to -0.8: REPORT.md, "Real flights").
defaults:
  - vehicle_schema
  - _self_
_target_: knode_bench.physics.params.VehicleParams
mass: 0.045               # kg
Jxx: 2.3951e-5            # kg*m^2
Jyy: 2.3951e-5            # kg*m^2
Jzz: 5.9e-5              # kg*m^2 (RotorPy's, by fit; the benchmark's: 3.2347e-6)
arm_length: 0.04992179    # m, = 0.0353 m lever per axis * sqrt 2
k_thrust: 3.72e-8         # N/(rad/s)^2
k_drag: 7.74e-12          # N*m/(rad/s)^2 (the benchmark's Kc; gamma = 2.08e-4 m)
rotor_speed_min: 0.0      # rad/s
rotor_speed_max: 2436.0   # rad/s (thrust-to-weight 2: 4 k w^2 = 2 m g)
gravity: 9.81             # m/s^2
rotor_layout: x_crazyflie
motor_tau: 0.03           # s, the rotors' lag fitted to the flights' command -> speed (median of
                          #    the per-flight fits: REPORT.md, "Real flights"; not the import's imu_lag)
motor_delay: 0.01         # s, the fitted delay: 1 sample at 100 Hz on 20 of the 21 flights
