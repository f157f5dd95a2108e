# Crazyflie 2.x (paper Sec. IV-A; Förster 2015). Units on every constant.
defaults:
  - vehicle_schema
  - _self_
_target_: knode_bench.physics.params.VehicleParams
mass: 0.03              # kg
Jxx: 1.43e-5            # kg*m^2
Jyy: 1.43e-5            # kg*m^2
Jzz: 2.89e-5            # kg*m^2
arm_length: 0.046       # m
k_thrust: 2.3e-8        # N/(rad/s)^2
k_drag: 7.8e-11         # N*m/(rad/s)^2  (gamma = k_drag / k_thrust = 3.39e-3 m)
rotor_speed_min: 0.0    # rad/s
rotor_speed_max: 2500.0 # rad/s  (0.144 N per motor, 0.575 N total: thrust/weight 1.95)
gravity: 9.81           # m/s^2
motor_tau: 0.072        # s, rotor time constant (RotorPy's crazyflie_params, the same Crazyflie 2.0
                        #    numbers): read only by mpc/motor=first_order and a plant with motors
motor_delay: 0.0        # s, command to rotors (a motor-aware MPC's default)
