# Cascade nominal model (Sec. IV-A): double integrator in the acceleration command.
defaults:
  - nominal_schema
  - _self_
_target_: knode_bench.models.TranslationalModel
