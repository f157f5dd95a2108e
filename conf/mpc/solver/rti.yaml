# Gauss-Newton real-time iteration (schema RTISolverConf): one QP per step, solved by a
# Riccati recursion in a compiled (-O3) CasADi function (`jit`, `riccati`); qrqp takes over
# when a bound is active. With a learned residual: its Jacobian held over each RK4 step
# (`hold_residual_jacobian`), and a KNODE MLP as generated C loops linked into that function
# (`compiled_residual`; knode_bench/models/mlp_kernel.py). docs/findings.md, "Models inside the MPC".
defaults:
  - rti_schema
  - _self_
_target_: knode_bench.control.solvers.RTISolver
