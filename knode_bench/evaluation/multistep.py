"""Multi-step open-loop prediction of recorded flights (the nano-drone benchmark's protocol).

From every valid start sample i of a test flight, a predictor rolls the state forward on the
recorded rotor speeds omega[i], ..., omega[i + H - 1] (each held over one sample) and is
scored against the recorded states x[i + 1], ..., x[i + H]:

* position, velocity, body rate: the norm of the error vector [m, m/s, rad/s];
* rotation: the geodesic angle between the quaternions, 2 acos |<q, q_ref>| [rad].

A start is valid when H samples follow it and its state row is not a repeat of the row
before (rows resampled from asynchronous messages repeat the last state). MAE at each h is
the mean over the valid starts; the "sum" is the MAE summed over h = 1...H.
"""

from __future__ import annotations

from typing import Mapping, Optional, Protocol

import numpy as np
import pandas as pd

from knode_bench.physics.layout import QUATERNION_LAYOUT
from knode_bench.physics.quaternion import OMEGA, POS, QUAT, VEL
from knode_bench.records.flight_log import ROTOR_SPEEDS

HORIZON = 50  # samples (0.5 s at 100 Hz): the benchmark's longest horizon
ERRORS = ("position", "velocity", "rotation", "body_rate")  # metric names
BLOCK = 50  # start points per bootstrap block


class Predictor(Protocol):
    name: str

    def predict(self, x0: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray: ...


def states(log: pd.DataFrame) -> np.ndarray:
    """(N, 13) quaternion states of a v2 flight log."""
    return log[list(QUATERNION_LAYOUT.state)].to_numpy(float)


def valid_starts(n: int, horizon: int, repeated: Optional[np.ndarray] = None) -> np.ndarray:
    """Start rows with ``horizon`` rows after them, less repeated state rows."""
    idx = np.arange(max(0, n - horizon))
    if repeated is not None:
        idx = idx[~np.asarray(repeated, bool)[idx]]
    return idx


def geodesic(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Rotation angle [rad] between unit quaternions (..., 4): 2 acos |<q, q_ref>|."""
    dot = np.abs(np.sum(q * q_ref, axis=-1) /
                 (np.linalg.norm(q, axis=-1) * np.linalg.norm(q_ref, axis=-1)))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def errors(pred: np.ndarray, truth: np.ndarray) -> dict[str, np.ndarray]:
    """{metric: (S, H) error} of predicted against recorded states (S, H, 13)."""
    return {"position": np.linalg.norm(pred[..., POS] - truth[..., POS], axis=-1),
            "velocity": np.linalg.norm(pred[..., VEL] - truth[..., VEL], axis=-1),
            "rotation": geodesic(pred[..., QUAT], truth[..., QUAT]),
            "body_rate": np.linalg.norm(pred[..., OMEGA] - truth[..., OMEGA], axis=-1)}


def flight_errors(predictor: Predictor, log: pd.DataFrame, horizon: int = HORIZON,
                  dt: Optional[float] = None) -> dict[str, np.ndarray]:
    """{metric: (S, H)} of one flight's valid starts (``state_repeat``: a log column, where
    the importer marked repeated state rows)."""
    x = states(log)
    omega = log[list(ROTOR_SPEEDS)].to_numpy(float)
    dt = float(np.median(np.diff(log["t"].to_numpy(float)))) if dt is None else dt
    rep = log["state_repeat"].to_numpy(bool) if "state_repeat" in log else None
    starts = valid_starts(len(x), horizon, rep)
    steps = starts[:, None] + np.arange(horizon)[None, :]  # (S, H): the input rows
    pred = predictor.predict(x[starts], omega[steps], dt)
    return errors(pred, x[steps + 1])


def summary(err: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """{mae_<metric>: (H,), rmse_<metric>: (H,)} over the start points."""
    out = {}
    for m, e in err.items():
        out[f"mae_{m}"] = e.mean(axis=0)
        out[f"rmse_{m}"] = np.sqrt((e ** 2).mean(axis=0))
    return out


def block_bootstrap(per_flight: Mapping[str, Mapping[str, np.ndarray]], horizons, n: int,
                    rng: np.random.Generator, block: int = BLOCK,
                    level: float = 0.95) -> pd.DataFrame:
    """Intervals of the pooled MAE at ``horizons`` and summed over h: resample the test
    flights, then blocks of ``block`` consecutive start points within each, ``n`` times.

    Args:
        per_flight: {flight: {error: (S_f, H)}} (flight_errors).
    Returns:
        long-form rows: metric (mae_<error>), horizon (steps; -1: the sum over h), estimate
        (the pooled MAE of all start points), lo, hi (the ``level`` percentile interval),
        resamples.
    """
    flights = list(per_flight)
    sums, counts, owner = [], [], []  # per block: error sums (4, H), starts, flight index
    for fi, f in enumerate(flights):
        e = np.stack([per_flight[f][m] for m in ERRORS], axis=1)  # (S, 4, H)
        for i in range(0, len(e), block):
            sums.append(e[i:i + block].sum(axis=0))
            counts.append(len(e[i:i + block]))
            owner.append(fi)
    sums, counts, owner = np.array(sums), np.array(counts, float), np.array(owner)
    members = [np.flatnonzero(owner == fi) for fi in range(len(flights))]
    cols = [h - 1 for h in horizons]
    stats = np.empty((n, len(ERRORS), len(cols) + 1))
    for r in range(n):
        ids = np.concatenate([members[fi][rng.integers(len(members[fi]), size=len(members[fi]))]
                              for fi in rng.integers(len(flights), size=len(flights))])
        mae = sums[ids].sum(axis=0) / counts[ids].sum()  # (4, H)
        stats[r] = np.concatenate([mae[:, cols], mae.sum(axis=1, keepdims=True)], axis=1)
    est = sums.sum(axis=0) / counts.sum()
    est = np.concatenate([est[:, cols], est.sum(axis=1, keepdims=True)], axis=1)
    lo, hi = np.quantile(stats, [(1 - level) / 2, (1 + level) / 2], axis=0)
    rows = [{"metric": f"mae_{m}", "horizon": int(h), "estimate": float(est[i, j]),
             "lo": float(lo[i, j]), "hi": float(hi[i, j]), "resamples": int(n)}
            for i, m in enumerate(ERRORS) for j, h in enumerate([*horizons, -1])]
    return pd.DataFrame(rows)
