"""True plants the controllers fly: simulated (nominal + drag); later rotorpy and recorded logs."""

from knode_bench.plants.sim import PlantSegment, SimulatedPlant

__all__ = ["PlantSegment", "SimulatedPlant"]
