"""Training-set coverage facts (heading swept, take-off ramp share) on flights of known shape."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from knode_bench.physics.layout import INPUT_NAMES, STATE_NAMES
from knode_bench.training.coverage import (CRUISE_SHARE, coverage_metrics, heading_span_deg,
                                           ramp_share)
from knode_bench.training.data import Dataset, Trajectory

pytestmark = pytest.mark.unit


def arc(radius: float, speed: float, ramp_s: float, duration: float, dt: float = 0.002):
    """A circle flown counter-clockwise from hover: speed ramps linearly over ramp_s."""
    t = np.arange(0.0, duration, dt)
    v = speed * np.clip(t / ramp_s, 0.0, 1.0)
    angle = np.cumsum(v) * dt / radius  # rad travelled along the circle
    x = np.zeros((len(t), len(STATE_NAMES)))
    x[:, STATE_NAMES.index("vx")] = -v * np.sin(angle)
    x[:, STATE_NAMES.index("vy")] = v * np.cos(angle)
    return Trajectory("train0", "train", radius, speed, t, x, np.zeros((len(t), len(INPUT_NAMES)))), angle


def test_heading_span_is_the_angle_travelled():
    traj, angle = arc(3.0, 1.0, 2.0, 8.0)
    moving = np.abs(traj.x[:, STATE_NAMES.index("vy")]) > 0 + 0.05  # heading starts at +y
    expected = np.degrees(angle[-1] - angle[np.argmax(moving)])
    assert heading_span_deg(traj, STATE_NAMES) == pytest.approx(expected, abs=0.5)
    assert 120 < heading_span_deg(traj, STATE_NAMES) < 140  # ~ (8 - 1) m / 3 m


def test_ramp_share_is_the_time_to_cruise_speed():
    traj, _ = arc(3.0, 1.0, 2.0, 8.0)
    assert ramp_share(traj, STATE_NAMES) == pytest.approx(CRUISE_SHARE * 2.0 / 8.0, abs=1e-3)
    hover = Trajectory("h", "train", 1.0, 1.0, traj.t, np.zeros_like(traj.x), traj.u)
    assert ramp_share(hover, STATE_NAMES) == 1.0 and np.isnan(heading_span_deg(hover, STATE_NAMES))


def test_dataset_metrics_span_its_flights():
    frames = []
    for k, radius in enumerate((3.0, 6.0)):
        traj, _ = arc(radius, 1.0, 2.0, 8.0)
        df = pd.DataFrame(traj.x, columns=list(STATE_NAMES))
        df[list(INPUT_NAMES)] = 0.0
        df.insert(0, "t", traj.t)
        df.insert(0, "speed", 1.0), df.insert(0, "radius", radius)
        df.insert(0, "split", "train"), df.insert(0, "traj_id", f"train{k}")
        frames.append(df)
    m = coverage_metrics(Dataset(pd.concat(frames, ignore_index=True), "c", "s"))
    assert m["data_flights"] == 2.0 and m["data_cruise_share"] == CRUISE_SHARE
    assert m["data_heading_span_max_deg"] == pytest.approx(2 * m["data_heading_span_min_deg"],
                                                           rel=0.01)
    assert m["data_ramp_share_min"] == pytest.approx(m["data_ramp_share_max"])
    assert coverage_metrics(Dataset(pd.concat(frames, ignore_index=True), "c", "s"), "val") == {}
