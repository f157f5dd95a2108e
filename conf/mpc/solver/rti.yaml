defaults:
  - rti_schema
  - _self_
