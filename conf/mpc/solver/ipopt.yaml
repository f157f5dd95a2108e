defaults:
  - nlp_schema
  - _self_
plugin: ipopt
