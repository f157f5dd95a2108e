# The physical experiments' training data (Sec. IV-A): circles of 0.5 m and 1 m at 0.5 m/s,
# ~76 s each, flown with nominal MPC through the cascade on the configured plant (rotorpy,
# or your logs with plant=recorded). A 20 s circle of 0.75 m is held out to pick the KNODE
# checkpoint (the paper does not say how it validated). Velocities from positions, then a
# zero-phase 5th-order Butterworth low-pass before training.
defaults:
  - cascade_data_schema
  - /mpc@mpc: cascade
  - /mocap@mocap: vicon
  - _self_
train:
  - {radius: 0.5, speed: 0.5}
  - {radius: 1.0, speed: 0.5}
validation:
  - {radius: 0.75, speed: 0.5, duration: "${oc.select:cascade_val_duration,20.0}"}
# s per training flight; `+cascade_data_duration=20 +cascade_val_duration=5` shortens both
# for every cascade task at once (make reproduce-quick)
duration: ${oc.select:cascade_data_duration,76.0}
seed: 1000
velocity: from_positions
latency_frames: ${.mocap.latency_frames}  # align poses with the commands they answer (known latency)
filter: {order: 5, cutoff_hz: 5.0}
traj: {height: 1.0, phase: 0.0, ramp_time: 2.0}
