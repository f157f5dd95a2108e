"""Tracking metrics as pure functions of flown and reference positions."""

from __future__ import annotations

import numpy as np


def resample(t: np.ndarray, values: np.ndarray, dt: float) -> np.ndarray:
    """Values (M, d) at times t (M,) linearly resampled every dt s from t[0]."""
    grid = np.arange(t[0], t[-1] + 1e-12, dt)
    return np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])


def dtw_distance(a: np.ndarray, b: np.ndarray) -> float:
    """DTW between two paths (K, d) and (L, d) with Euclidean ground distance, m.

    Same definition as tslearn.metrics.dtw, which the paper used (sqrt of the smallest sum
    of squared point distances over warping paths; the tests check equality with tslearn).
    Computed over anti-diagonals in numpy: ~40 ms at 2000 x 2000, and no 5-10 s numba
    compilation per process. The value grows with the sampling density, so every
    comparison here uses the same resampling interval.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    if n == 0 or m == 0:
        raise ValueError("dtw_distance needs two non-empty paths")
    prev2 = np.full(n + 1, np.inf)  # diagonal k-2, indexed by i + 1
    prev = np.full(n + 1, np.inf)  # diagonal k-1
    for k in range(n + m - 1):
        i = np.arange(max(0, k - m + 1), min(n - 1, k) + 1)
        cost = np.sum((a[i] - b[k - i]) ** 2, axis=1)
        cur = np.full(n + 1, np.inf)
        if k == 0:
            cur[1] = cost[0]
        else:
            cur[i + 1] = cost + np.minimum(np.minimum(prev[i], prev[i + 1]), prev2[i])
        prev2, prev = prev, cur
    return float(np.sqrt(prev[n]))


def tracking_metrics(t: np.ndarray, pos: np.ndarray, pos_ref: np.ndarray,
                     dtw_dt: float = 0.01) -> dict[str, float]:
    """3-D and planar DTW (on positions resampled every dtw_dt s), RMSE and max error, m.

    Args:
        t: sample times (M,), s.
        pos, pos_ref: flown and reference positions (M, 3) at those times, m.
    """
    err = np.linalg.norm(pos - pos_ref, axis=1)
    flown, ref = resample(t, pos, dtw_dt), resample(t, pos_ref, dtw_dt)
    return {
        "dtw_3d": dtw_distance(flown, ref),
        "dtw_planar": dtw_distance(flown[:, :2], ref[:, :2]),
        "rmse": float(np.sqrt(np.mean(err**2))),
        "max_error": float(np.max(err)),
    }


def solver_metrics(solve_time: np.ndarray, success: np.ndarray) -> dict[str, float]:
    """Median and 99th-percentile solve time (ms) and the number of failed solves."""
    ms = 1e3 * np.asarray(solve_time, dtype=float)
    return {
        "solve_ms_median": float(np.median(ms)),
        "solve_ms_p99": float(np.percentile(ms, 99)),
        "failed_solves": float(np.sum(~np.asarray(success, dtype=bool))),
    }
