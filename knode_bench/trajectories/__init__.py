"""Reference trajectories: analytic position/velocity/acceleration along closed paths."""

from knode_bench.trajectories.base import PathReference, Reference, ReferenceSample
from knode_bench.trajectories.paths import Circle, Lemniscate

__all__ = ["Circle", "Lemniscate", "PathReference", "Reference", "ReferenceSample"]
