# Default: Gauss-Newton real-time iteration, Riccati QP (qrqp when a bound is active), -O3 JIT.
defaults:
  - mpc_schema
  - solver: rti
  - motor: none
  - _self_
_target_: knode_bench.control.mpc.MPC
