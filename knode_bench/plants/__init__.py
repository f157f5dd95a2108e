"""True plants the controllers fly (protocols in ``base``): simulated, RotorPy, recorded logs.

Only the simulated plant is imported here; ``plants.rotorpy`` imports RotorPy when a plant
is built, ``plants.recorded`` reads parquet logs.
"""

from knode_bench.plants.base import (FlightLogPlant, PlantSegment, SampledPlant, SetPoint,
                                     SetpointPlant)
from knode_bench.plants.sim import SimulatedPlant

__all__ = ["FlightLogPlant", "PlantSegment", "SampledPlant", "SetPoint", "SetpointPlant",
           "SimulatedPlant"]
