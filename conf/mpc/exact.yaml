# Accuracy reference: the exact NLP solved to convergence by ipopt (MUMPS; never HSL).
defaults:
  - mpc_schema
  - solver: ipopt
  - motor: none
  - _self_
_target_: knode_bench.control.mpc.MPC
