"""Reference trajectories: analytic position/velocity/acceleration along closed paths."""

from knode_bench.trajectories.base import ArcLengthPath, PathReference, Reference, ReferenceSample
from knode_bench.trajectories.paths import Circle, Lemniscate
from knode_bench.trajectories.spatial import Helix, TiltedLemniscate, Trefoil, WavyCircle

__all__ = ["ArcLengthPath", "Circle", "Helix", "Lemniscate", "PathReference", "Reference",
           "ReferenceSample", "TiltedLemniscate", "Trefoil", "WavyCircle"]
