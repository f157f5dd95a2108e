"""Interpolation or extrapolation: how much of a flight lies outside a model's training data.

A flight sample is its (velocity, acceleration), 6 components in m/s and m/s^2, each
divided by the training data's standard deviation of that component (at least ``FLOOR``,
so a component the training data never moved in, e.g. v_z of planar circles, counts in
units of FLOOR rather than blowing up). A sample is *outside the envelope* when its
nearest training sample is farther than the 99th percentile of the training samples' own
nearest-neighbour distances (#14). A recorded flight's samples lie on a curve, each next to
the previous one, so a training sample's own neighbour is taken among the samples that
are not its own flight's within ``DECORRELATION_S``: the threshold is then how far apart
the data's independent samples lie (with the neighbour next in time it would be the
sampling step, and every flight off a training curve would count as outside).
``outside_fraction`` is the share of a flight's samples outside: 0 is interpolation
throughout, 1 extrapolation throughout.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

FLOOR = 0.05  # m/s for the velocity components, m/s^2 for the accelerations
QUANTILE = 0.99  # of the training samples' own nearest-neighbour distances
STRIDE_S = 0.05  # s between the samples kept (the MPC's step; 2 ms recordings: every 25th)
DECORRELATION_S = 1.0  # s: a training sample's own flight within this is not its neighbour


@dataclass(frozen=True)
class Envelope:
    """Training samples (N, 6) scaled by ``scale`` (6,), and the distance ``threshold``
    (scaled units) beyond which a sample is outside."""

    points: np.ndarray
    scale: np.ndarray
    threshold: float

    def __post_init__(self) -> None:
        from scipy.spatial import cKDTree

        object.__setattr__(self, "_tree", cKDTree(self.points))

    def distances(self, samples: np.ndarray) -> np.ndarray:
        """Scaled distance (K,) from each of samples (K, 6) to its nearest training sample."""
        d, _ = self._tree.query(np.asarray(samples, float) / self.scale, k=1)
        return d


def kinematics(t: np.ndarray, vel: np.ndarray,
               stride_s: float = STRIDE_S) -> tuple[np.ndarray, np.ndarray]:
    """([v, dv/dt] (K', 6), their times (K',) s) from times t (K,) s and velocities vel
    (K, 3) m/s, every ``stride_s`` seconds (central differences on the full recording,
    then thinned)."""
    t, vel = np.asarray(t, float), np.asarray(vel, float)
    if len(t) < 3:
        return np.empty((0, 6)), np.empty(0)
    acc = np.gradient(vel, t, axis=0)
    step = max(1, int(round(stride_s / float(np.median(np.diff(t))))))
    return np.hstack([vel, acc])[::step], t[::step]


# Histogram bins of [v, |dv/dt|] (kinematics) that the report compares between a model's
# training flights and the evaluation flights (reports/generalisation.py reads the edges
# from the table): columns 0-2 of kinematics' samples and the norm of columns 3-5
HIST_EDGES = {"vx": np.linspace(-2.0, 2.0, 21), "vy": np.linspace(-2.0, 2.0, 21),  # m/s
              "vz": np.linspace(-1.0, 1.0, 21), "acc": np.linspace(0.0, 5.0, 21)}  # m/s^2


def histogram_frame(samples: np.ndarray) -> pd.DataFrame:
    """Long-form shares of kinematics' samples (K, 6) per HIST_EDGES bin: columns
    variable, lo, hi, share (values beyond the edges count in the end bins)."""
    values = {"vx": samples[:, 0], "vy": samples[:, 1], "vz": samples[:, 2],
              "acc": np.linalg.norm(samples[:, 3:6], axis=1)}
    rows = []
    for name, edges in HIST_EDGES.items():
        counts, _ = np.histogram(np.clip(values[name], edges[0], edges[-1]), edges)
        share = counts / max(1, counts.sum())
        rows += [{"variable": name, "lo": float(lo), "hi": float(hi), "share": float(f)}
                 for lo, hi, f in zip(edges[:-1], edges[1:], share)]
    return pd.DataFrame(rows, columns=["variable", "lo", "hi", "share"])


def _own_neighbour(points: np.ndarray, flight: np.ndarray, t: np.ndarray,
                   window: float) -> np.ndarray:
    """Distance (N,) from each point to its nearest point not of its own flight within
    ``window`` s (inf when there is none)."""
    from scipy.spatial import cKDTree

    tree, n = cKDTree(points), len(points)
    out = np.full(n, np.inf)
    todo = np.arange(n)
    k = min(n, 64)
    while len(todo):
        d, j = tree.query(points[todo], k=k)
        d, j = d.reshape(len(todo), -1), j.reshape(len(todo), -1)
        near = (flight[j] == flight[todo, None]) & (np.abs(t[j] - t[todo, None]) <= window)
        ok = ~near
        found = ok.any(axis=1)
        first = np.argmax(ok, axis=1)
        out[todo[found]] = d[found, first[found]]
        if k == n:
            break
        todo, k = todo[~found], min(n, 4 * k)
    return out


def fit_envelope(samples: np.ndarray, flight: np.ndarray, t: np.ndarray,
                 quantile: float = QUANTILE, floor: float = FLOOR,
                 window: float = DECORRELATION_S) -> Envelope:
    """The envelope of training samples (N, 6) [v, a] (N >= 2) of flights ``flight`` (N,)
    (any labels) at times ``t`` (N,) s."""
    samples = np.asarray(samples, float)
    if samples.ndim != 2 or samples.shape[1] != 6 or len(samples) < 2:
        raise ValueError(f"training samples of shape {samples.shape}; need (N >= 2, 6)")
    scale = np.maximum(samples.std(axis=0), floor)
    points = samples / scale
    d = _own_neighbour(points, np.asarray(flight), np.asarray(t, float), window)
    d = d[np.isfinite(d)]
    return Envelope(points, scale, float(np.quantile(d, quantile)) if len(d) else 0.0)


def outside_fraction(envelope: Envelope, samples: np.ndarray) -> float:
    """Share of samples (K, 6) outside the envelope (NaN for no samples)."""
    samples = np.asarray(samples, float)
    if not len(samples):
        return float("nan")
    return float(np.mean(envelope.distances(samples) > envelope.threshold))
