# The physical experiments' MPC (Sec. IV-A): translational model, 3-D acceleration commands,
# one real-time iteration per mocap frame (dt = 1/98 s), 50 intervals (0.51 s).
defaults:
  - cascade_mpc_schema
  - solver: rti
  - motor: none
  - _self_
_target_: knode_bench.control.mpc.MPC
horizon: 50
dt: 0.01020408163265306  # s, = 1 / mocap.rate_hz
