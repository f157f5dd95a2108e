"""Structured-config schemas of the data specs (``conf/data/``): what each generator reads.

Split from :mod:`knode_bench.config.schema` (which imports and registers them) to keep
each module short; same conventions (``???``: no sensible default).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from omegaconf import MISSING

from knode_bench.config.structured import builds

P = "knode_bench."


@dataclass
class FlightConf:
    radius: float = MISSING  # m
    speed: float = MISSING  # m/s
    phase: float = 0.0  # rad, start point on the circle (sets which headings are flown)
    duration: Optional[float] = None  # s; null = the dataset's duration


# the data flights' circle; each flight gives its radius and speed
DataTrajConf = builds(P + "trajectories.Circle", exclude=("radius", "speed"))


@dataclass
class DataConf:
    generator: str = "knode_bench.training.data.generate"  # builds the table from the spec
    train: List[FlightConf] = MISSING
    validation: List[FlightConf] = MISSING
    duration: float = 8.0  # s per flight
    traj: DataTrajConf = field(default_factory=DataTrajConf)
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    mpc: Any = MISSING
    inputs: str = "commanded"  # the input columns: commanded | rotors (training/data.py)


@dataclass
class RealDataConf:
    """data=nanodrone (training/real_data.py): a plant's recorded flights as training data."""

    generator: str = "knode_bench.training.real_data.generate"
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    fill_repeats: bool = True  # repeated state rows interpolated between their neighbours


@dataclass
class FilterConf:
    order: int = 5  # fifth-order Butterworth (paper)
    cutoff_hz: float = 5.0  # Hz
    commands: bool = False  # filter the acceleration commands too


@dataclass
class CascadeDataConf:
    generator: str = "knode_bench.training.cascade_data.generate"
    train: List[FlightConf] = MISSING
    validation: List[FlightConf] = MISSING
    duration: float = 76.0  # s per flight (paper: ~76 s)
    seed: int = 1000  # noise seed of the first data flight (flight k uses seed + k)
    velocity: str = "from_positions"  # from_positions | logged
    latency_frames: int = 0  # mocap frames between pose capture and command (log alignment)
    conditions: str = "drawn"  # a lab's run conditions: drawn per flight | mean (no noise)
    filter: FilterConf = field(default_factory=FilterConf)
    traj: DataTrajConf = field(default_factory=DataTrajConf)
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    mocap: Any = MISSING
    mpc: Any = MISSING


@dataclass
class EnvelopeDataConf:
    """data=envelope (training/envelope_data.py): random smooth 3-D paths over the grids'
    flight envelope, no evaluation family."""

    generator: str = "knode_bench.training.envelope_data.generate"
    flights: int = 12  # training flights
    validation_flights: int = 2
    duration: float = 10.0  # s per flight
    speeds: List[float] = field(default_factory=lambda: [0.5, 1.75])  # m/s, path speeds
    radii: List[float] = field(default_factory=lambda: [2.0, 7.0])  # m, horizontal sizes
    dz: float = 1.0  # m, the height harmonics' unit
    harmonics: int = 3  # Fourier harmonics per curve
    max_acc: float = 4.0  # m/s^2, at the path speed (the grids reach ~3.8 on a trefoil)
    max_climb_deg: float = 30.0  # deg, steepest slope of a path
    seed: int = 0  # the design's seed (fixed: every model seed sees the same flights)
    # extra training flights, one along each shape (name -> a traj config with its own radius
    # and speed) but the one whose _target_ is leave_out ("none": all); data=envelope: none
    shapes: Dict[str, Any] = field(default_factory=dict)
    leave_out: str = "none"
    plant: Any = "${plant}"
    vehicle: Any = "${vehicle}"
    mpc: Any = MISSING
    inputs: str = "commanded"  # the input columns: commanded | rotors (training/data.py)
