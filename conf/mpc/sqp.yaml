# Gauss-Newton SQP: the RTI machinery iterated 5 times per control step.
defaults:
  - mpc_schema
  - solver: rti
  - _self_
solver:
  iterations: 5
