# Simulated true plant: nominal dynamics + the configured drag, RK45 sampled every 2 ms.
defaults:
  - plant_schema
  - _self_
_target_: knode_bench.plants.sim.SimulatedPlant
name: sim_drag
drag: ${drag}
