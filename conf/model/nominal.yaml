# Nominal model, Eq. 5 (no drag): the paper's nominal MPC.
defaults:
  - nominal_schema
  - _self_
