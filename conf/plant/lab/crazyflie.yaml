# The calibrated lab (#15, docs/physical_analog.md): what a Crazyflie under motion capture has
# and RotorPy leaves out. Vehicle properties are fixed (training and test flights alike); run
# conditions are drawn from each run's seed. Each value's source or status:
defaults:
  - lab_schema
  - _self_
_target_: knode_bench.plants.lab.Lab
name: crazyflie
# --- vehicle (fixed) ---
# per-motor thrust/yaw-coefficient spread, 1 sigma. Assumed: motors and propellers of one
# batch differ by a few percent; we know of no published per-unit spread for the Crazyflie.
motor_spread: 0.02
vehicle_seed: 7
# roll/pitch of the on-board attitude estimate against the body, deg (|tilt| 1.41 deg). The
# issue's 1-2 deg from IMU mounting and the CoM offset of markers and battery; Bitcraze's
# client has roll/pitch trim settings for exactly this.
trim_deg: [1.0, -1.0]
# the room's mean airflow, m/s. Assumed: below the 0.2 m/s that ASHRAE Standard 55 takes
# as still air in occupied rooms.
room_wind: [0.1, 0.0, 0.0]
# --- run conditions (per run, from its seed) ---
# thrust factor at take-off against the controller's k_eta (uniform per run) and its sag,
# 1 and 1/s. Thrust per motor command falls with the battery voltage (Foerster 2015, "System
# identification of the Crazyflie 2.0 nano quadrocopter", ETH Zurich, thrust vs PWM and
# voltage); the range (a battery between full and half charge, 20 s flights losing ~2 %) is
# this emulation's choice.
battery_thrust: [0.92, 0.98]
battery_sag_per_s: 0.001
# horizontal gusts: amplitude (uniform per run) m/s, random direction and phase, period s;
# RotorPy's SinusoidWind form (rotorpy.wind.default_winds), our values (light room airflow).
gust_amplitude: [0.0, 0.2]
gust_period_s: 5.0
# motor-speed noise added to the rotor speeds every inner period, rad/s (RotorPy's
# motor_noise_std, 0 in its Crazyflie file; added as Multirotor.step does): with the motors'
# 0.072 s lag it settles at ~8 rad/s, 0.5 % of the hover speed (~1800 rad/s); our value.
motor_noise_std: 2.0
# base station -> vehicle radio: delay + U(0, jitter) s per packet. With the mocap's one frame
# (10.2 ms) the pose-to-actuation latency is 20-28 ms: Crazyswarm (Preiss et al., ICRA 2017)
# measured 11-26 ms end to end, before a base-station MPC's extra hop.
radio_delay_s: 0.010
radio_jitter_s: 0.008
# the on-board controller acts on the estimate (the last pose received, extrapolated with the
# base station's velocity from differences), not the true state
onboard_estimate: true
# the firmware's position integrator on set-point minus estimate, per axis x, y, z: gain
# N/(m s) and clip m s, the defaults of the Crazyflie firmware's Mellinger controller
# (bitcraze/crazyflie-firmware, controller_mellinger.c: ki_xy = ki_z = 0.05, i_range_xy = 2.0,
# i_range_z = 0.4). Its attitude integrator (ki_m_xy, 0 by default in several firmware
# releases) and its yaw-moment integrator are not emulated.
integrator_gain: [0.05, 0.05, 0.05]
integrator_limit: [2.0, 2.0, 0.4]
