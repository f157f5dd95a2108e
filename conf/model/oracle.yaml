# The true simulated dynamics (nominal + configured drag): the best any learned model can do.
defaults:
  - oracle_schema
  - _self_
