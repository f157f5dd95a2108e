# The true simulated dynamics (nominal + configured drag): the best any learned model can do.
defaults:
  - oracle_schema
  - _self_
_target_: knode_bench.models.OracleModel
