"""What a training set covers: facts the report quotes to explain where a model can work.

Measured on the recorded states, not on the data spec: the heading swept by each flight
(the direction of the horizontal velocity, unwrapped) and the share of each flight that is
the take-off ramp from hover (samples whose horizontal speed is below ``CRUISE_SHARE`` of
the flight's commanded speed). The train task records them as metrics of the model it
trains, so the report reads them from the tables.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from knode_bench.training.data import Dataset, Trajectory

CRUISE_SHARE = 0.9  # 1: a sample is cruise once its horizontal speed reaches this share
MIN_SPEED = 0.05  # m/s: below this the heading of the velocity is undefined (hover)
VELOCITY = ("vx", "vy")  # the horizontal velocity components, m/s


def _horizontal_speed(traj: Trajectory, state: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """(vx, vy) of every sample, m/s, shapes (K,)."""
    ix, iy = (list(state).index(n) for n in VELOCITY)
    return traj.x[:, ix], traj.x[:, iy]


def heading_span_deg(traj: Trajectory, state: Sequence[str]) -> float:
    """The heading range a flight sweeps, deg: max - min of the unwrapped direction of the
    horizontal velocity over the samples faster than MIN_SPEED (nan when none is)."""
    vx, vy = _horizontal_speed(traj, state)
    moving = np.hypot(vx, vy) > MIN_SPEED
    if not moving.any():
        return float("nan")
    heading = np.unwrap(np.arctan2(vy[moving], vx[moving]))
    return float(np.degrees(heading.max() - heading.min()))


def ramp_share(traj: Trajectory, state: Sequence[str]) -> float:
    """The share of a flight's samples, from its start, before its horizontal speed first
    reaches CRUISE_SHARE of the commanded speed (1 when it never does)."""
    vx, vy = _horizontal_speed(traj, state)
    cruise = np.flatnonzero(np.hypot(vx, vy) >= CRUISE_SHARE * traj.speed)
    return float(cruise[0] / len(vx)) if cruise.size else 1.0


def coverage_metrics(dataset: Dataset, split: str = "train") -> dict[str, float]:
    """Metrics of a dataset's flights in ``split``: the smallest and largest heading span
    (deg), the smallest and largest take-off-ramp share (1), the speed share that ends the
    ramp (CRUISE_SHARE, for the report's text) and the number of flights;
    {} when the layout has no horizontal velocity."""
    state = list(dataset.layout.state)
    trajs = dataset.trajectories(split)
    if not trajs or not set(VELOCITY) <= set(state):
        return {}
    spans = [heading_span_deg(t, state) for t in trajs]
    ramps = [ramp_share(t, state) for t in trajs]
    return {"data_heading_span_min_deg": float(np.nanmin(spans)),
            "data_heading_span_max_deg": float(np.nanmax(spans)),
            "data_ramp_share_min": float(min(ramps)), "data_ramp_share_max": float(max(ramps)),
            "data_cruise_share": CRUISE_SHARE, "data_flights": float(len(trajs))}
