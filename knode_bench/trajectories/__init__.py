"""Reference trajectories: analytic position/velocity/acceleration along closed paths."""

from knode_bench.trajectories.base import ArcLengthPath, PathReference, Reference, ReferenceSample
from knode_bench.trajectories.paths import Circle, Lemniscate

__all__ = ["ArcLengthPath", "Circle", "Lemniscate", "PathReference", "Reference", "ReferenceSample"]
