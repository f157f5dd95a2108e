# Nominal model, Eq. 5 (no drag): the paper's nominal MPC.
defaults:
  - nominal_schema
  - _self_
_target_: knode_bench.models.NominalModel
display:             # the report's label and colour (no effect on any result)
  label: "nominal"
  mpc_label: "nominal MPC"
  colour: "tab:gray"
