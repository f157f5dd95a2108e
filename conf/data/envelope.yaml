# Envelope-covering training data (#14): random smooth closed 3-D paths over the grids'
# flight envelope (sizes 2-7 m, path speeds 0.5-1.75 m/s, slopes up to 30 deg, accelerations
# up to 4 m/s^2), flown by nominal MPC on the true plant; no evaluation family
# (knode_bench/training/envelope_data.py; the defaults live in EnvelopeDataConf).
#   python -m tasks.generate_data data=envelope
defaults:
  - envelope_data_schema
  - /mpc@mpc: rti
  - _self_
