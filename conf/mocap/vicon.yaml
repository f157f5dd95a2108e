# Motion capture as in the paper's lab (Sec. IV-A): Vicon poses at ~98 Hz; velocity estimated
# from positions on the base station. Noise/latency are this emulation's choices.
defaults:
  - mocap_schema
  - _self_
_target_: knode_bench.sensors.mocap.MotionCapture
rate_hz: 98.0
pos_noise_std: 3.0e-4   # m
att_noise_std: 2.0e-3   # rad
latency_frames: 1       # ~10 ms
vel_cutoff_hz: 12.0     # Hz, causal 2nd-order Butterworth on the finite differences
