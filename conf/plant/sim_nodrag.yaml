# Drag-free simulated plant (identical to the nominal model): a sanity baseline.
defaults:
  - plant_schema
  - _self_
_target_: knode_bench.plants.sim.SimulatedPlant
name: sim_nodrag
drag: null
