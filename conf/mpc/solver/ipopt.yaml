defaults:
  - nlp_schema
  - _self_
_target_: knode_bench.control.solvers.NLPSolver
plugin: ipopt
