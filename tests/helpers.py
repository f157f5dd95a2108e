"""Components used only by tests: they pass every check and fail at run time."""

from __future__ import annotations

from knode_bench.trajectories.paths import Circle


class BrokenCircle(Circle):
    """A circle whose reference cannot be sampled: a failure inside a job (not preflight)."""

    name = "circle"

    def sample(self, t):
        raise RuntimeError("bogus reference: sampling failed on purpose (tests)")
