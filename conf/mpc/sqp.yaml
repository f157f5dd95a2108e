# Gauss-Newton SQP: the RTI machinery iterated 5 times per control step.
defaults:
  - mpc_schema
  - solver: rti
  - motor: none
  - _self_
_target_: knode_bench.control.mpc.MPC
solver:
  iterations: 5
