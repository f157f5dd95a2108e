# Recorded flight logs in place of a simulated plant (schema: knode_bench/cascade/logs.py).
# Example: plant=recorded 'plant.flights=[{path: a.parquet, split: train}, {path: b.parquet,
# split: val}, {path: c.parquet, split: test}]'
defaults:
  - recorded_schema
  - _self_
_target_: knode_bench.plants.recorded.RecordedPlant
name: recorded
flights: ???
