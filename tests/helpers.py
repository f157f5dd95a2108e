"""Helpers shared by tests: a synthetic flight log, and a component that passes every check
and fails at run time."""

from __future__ import annotations

import numpy as np
import pandas as pd

from knode_bench.trajectories.paths import Circle


class BrokenCircle(Circle):
    """A circle whose reference cannot be sampled: a failure inside a job (not preflight)."""

    name = "circle"

    def sample(self, t):
        raise RuntimeError("bogus reference: sampling failed on purpose (tests)")


def synthetic_log(n: int = 300, rate: float = 98.0, radius: float = 0.5,
                  speed: float = 0.5) -> pd.DataFrame:
    """A schema-valid log of a perfect circle (for the validation and recorded-plant tests)."""
    t = np.arange(n) / rate
    w = speed / radius
    df = pd.DataFrame({"t": t, "x": radius * np.cos(w * t), "y": radius * np.sin(w * t),
                       "z": np.ones(n), "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0,
                       "ax_cmd": -w * speed * np.cos(w * t), "ay_cmd": -w * speed * np.sin(w * t),
                       "az_cmd": 0.0})
    return df
