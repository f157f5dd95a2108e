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


def check_reference(ref, speed: float, duration: float = 30.0, vel_tol: float = 1e-4):
    """Sample ref over duration (s) every 1 ms: its velocity and acceleration match finite
    differences of its positions, and after the ramp its 3-D path speed is ``speed``
    (m/s). Returns (t, sample)."""
    t = np.linspace(0.0, duration, int(round(duration * 1000)) + 1)
    s = ref.sample(t)
    h = t[1] - t[0]
    inner = slice(2, -2)
    assert np.max(np.abs(np.gradient(s.pos, h, axis=0) - s.vel)[inner]) < vel_tol
    assert np.max(np.abs(np.gradient(s.vel, h, axis=0) - s.acc)[inner]) < 1e-3
    cruise = np.linalg.norm(s.vel, axis=1)[t > ref.ramp_time]
    np.testing.assert_allclose(cruise, speed, rtol=1e-7)
    return t, s
