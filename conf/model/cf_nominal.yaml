# Cascade nominal model (Sec. IV-A): double integrator in the acceleration command.
defaults:
  - nominal_schema
  - _self_
_target_: knode_bench.models.TranslationalModel
display:             # the report's label and colour (no effect on any result)
  label: "nominal"
  mpc_label: "nominal MPC"
  colour: "tab:gray"
