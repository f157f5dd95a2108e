# The true simulated dynamics (nominal + configured drag): the best any learned model can do.
defaults:
  - oracle_schema
  - _self_
_target_: knode_bench.models.OracleModel
display:             # the report's label and colour (no effect on any result)
  label: "oracle"
  mpc_label: "oracle MPC"
  colour: "black"
