"""Tracking metrics as pure functions of flown and reference positions."""

from __future__ import annotations

import numpy as np
from numba import njit


def resample(t: np.ndarray, values: np.ndarray, dt: float) -> np.ndarray:
    """Values (M, d) at times t (M,) linearly resampled every dt s from t[0]."""
    grid = np.arange(t[0], t[-1] + 1e-12, dt)
    return np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])


@njit(cache=True, nogil=True)
def _dtw_sq(a: np.ndarray, b: np.ndarray) -> float:  # pragma: no cover - compiled
    n, m = a.shape[0], b.shape[0]
    prev = np.full(m + 1, np.inf)
    cur = np.full(m + 1, np.inf)
    prev[0] = 0.0
    for i in range(n):
        cur[0] = np.inf
        for j in range(m):
            d = 0.0
            for k in range(a.shape[1]):
                diff = a[i, k] - b[j, k]
                d += diff * diff
            best = prev[j]
            if prev[j + 1] < best:
                best = prev[j + 1]
            if cur[j] < best:
                best = cur[j]
            cur[j + 1] = d + best
        prev, cur = cur, prev
    return prev[m]


def dtw_distance(a: np.ndarray, b: np.ndarray) -> float:
    """DTW between two paths (K, d) and (L, d) with Euclidean ground distance, m.

    Same definition as tslearn.metrics.dtw, which the paper used (sqrt of the smallest sum
    of squared point distances over warping paths; the tests check equality with tslearn).
    A numba kernel compiled once per machine (cache=True; ~15 ms at 2000 x 2000, against
    ~220 ms for the numpy anti-diagonal version it replaced). The value grows with the
    sampling density, so every comparison here uses the same resampling interval.
    """
    a = np.ascontiguousarray(a, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    if len(a) == 0 or len(b) == 0:
        raise ValueError("dtw_distance needs two non-empty paths")
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise ValueError(f"dtw_distance needs (K, d) and (L, d) paths, got {a.shape}, {b.shape}")
    return float(np.sqrt(_dtw_sq(a, b)))


STILL = 1e-3  # m/s: below this reference speed the path has no direction (hover, ramp start)


def track_split(t: np.ndarray, pos: np.ndarray, pos_ref: np.ndarray) -> tuple[np.ndarray,
                                                                              np.ndarray]:
    """Along-track and cross-track parts of the position error (M,) each, m.

    The error e = pos - pos_ref at each sample is split along the reference's direction of
    travel (unit tangent of pos_ref, from its time derivative): along = e . tangent (signed:
    negative = behind the reference, the lag drag causes), cross = |e - along tangent|.
    Where the reference is still (< STILL m/s) all of the error counts as cross-track.
    """
    vel = np.gradient(pos_ref, t, axis=0) if len(t) > 1 else np.zeros_like(pos_ref)
    speed = np.linalg.norm(vel, axis=1)
    tangent = np.where(speed[:, None] > STILL, vel / np.maximum(speed, STILL)[:, None], 0.0)
    err = pos - pos_ref
    along = np.sum(err * tangent, axis=1)
    cross = np.linalg.norm(err - along[:, None] * tangent, axis=1)
    return along, cross


def tracking_metrics(t: np.ndarray, pos: np.ndarray, pos_ref: np.ndarray,
                     dtw_dt: float = 0.01) -> dict[str, float]:
    """3-D and planar DTW (on positions resampled every dtw_dt s), RMSE (3-D, and planar:
    x-y only), the 3-D RMSE's along- and
    cross-track parts (track_split; rmse^2 = rmse_along^2 + rmse_cross^2) and max error, m.

    ``dtw_3d_per_sample`` / ``dtw_planar_per_sample``: the DTW divided by the square root of
    the number of resampled reference points K, m: the root-mean-square point distance
    along the best warping path when that path has K steps. DTW (the paper's) grows with the
    flight's duration and the sampling; the per-sample value does not, so it compares
    flights of different lengths. A ratio of two flights' DTW with the same K, as every
    grid's "DTW / nominal's", is the same in both forms.

    Args:
        t: sample times (M,), s.
        pos, pos_ref: flown and reference positions (M, 3) at those times, m.
    """
    err = np.linalg.norm(pos - pos_ref, axis=1)
    along, cross = track_split(t, pos, pos_ref)
    flown, ref = resample(t, pos, dtw_dt), resample(t, pos_ref, dtw_dt)
    dtw_3d, dtw_planar = dtw_distance(flown, ref), dtw_distance(flown[:, :2], ref[:, :2])
    root_k = float(np.sqrt(len(ref)))
    return {
        "dtw_3d": dtw_3d,
        "dtw_planar": dtw_planar,
        "dtw_3d_per_sample": dtw_3d / root_k,
        "dtw_planar_per_sample": dtw_planar / root_k,
        "rmse": float(np.sqrt(np.mean(err**2))),
        "rmse_planar": float(np.sqrt(np.mean(np.sum((pos[:, :2] - pos_ref[:, :2])**2, axis=1)))),
        "rmse_along": float(np.sqrt(np.mean(along**2))),
        "rmse_cross": float(np.sqrt(np.mean(cross**2))),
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


def event_metrics(t: np.ndarray, err: np.ndarray, t_event: float, pre_s: float = 3.0,
                  window_s: float = 1.0, factor: float = 2.0,
                  floor: float = 0.005) -> dict[str, float]:
    """Tracking around an in-flight event (#16).

    Args:
        t: (K,) control-step times, s; err: (K,) position error norm there, m.
        t_event: s, when the plant changed; pre_s: s of flight before it that set the
            pre-event level; window_s: s of the trailing RMS that decides recovery;
            factor: recovered = the trailing RMS back within ``factor`` x the pre-event RMS,
            or within ``floor`` m where that is larger; floor: m, the band's least width.
            A learned model can fly sub-millimetre before the event, and then 2x its own
            level is a band of a millimetre or two, narrower than the run-to-run wobble of
            an online learner's refits and far below what the paper's figures resolve; the
            floor keeps the rule from rewarding a worse pre-event level with a wider band.
    Returns:
        pre_rmse, post_rmse (all of the flight after the event), peak_error (m);
        recovery_s: s after the event from which the trailing RMS stays inside the band to
        the end of the flight (0: it never left; NaN: not recovered by the end); recovered
        (1/0); the same without the floor (band = factor x pre only): recovery_strict_s,
        recovered_strict; event_time and after_s (s of flight after the event: the
        censoring time); the rule itself: recovery_factor, recovery_floor (m),
        recovery_window_s (s), for the report to state.
    """
    t, err = np.asarray(t, float), np.asarray(err, float)
    before = (t >= t_event - pre_s) & (t < t_event)
    after = t >= t_event
    if not after.any():  # the flight ended before the event (e.g. it diverged)
        return {k: float("nan") for k in ("pre_rmse", "post_rmse", "peak_error", "recovery_s",
                                          "recovered", "recovery_strict_s", "recovered_strict",
                                          "after_s")} | {"event_time": float(t_event),
                                                         "recovery_factor": float(factor),
                                                         "recovery_floor": float(floor),
                                                         "recovery_window_s": float(window_s)}
    pre = float(np.sqrt(np.mean(err[before] ** 2))) if before.any() else float("nan")
    out = {"pre_rmse": pre, "post_rmse": float(np.sqrt(np.mean(err[after] ** 2))),
           "peak_error": float(np.max(err[after])), "event_time": float(t_event),
           "after_s": float(t[-1] - t_event), "recovery_factor": float(factor),
           "recovery_floor": float(floor), "recovery_window_s": float(window_s)}
    sq = np.concatenate([[0.0], np.cumsum(err ** 2)])
    lo = np.searchsorted(t, t - window_s + 1e-9)  # the trailing window of each step
    trailing = np.sqrt((sq[1:] - sq[lo]) / (np.arange(1, len(t) + 1) - lo))
    idx = np.flatnonzero(after)
    for suffix, band in (("", max(factor * pre, floor)), ("_strict", factor * pre)):
        bad = idx[trailing[idx] > band]
        if not len(bad):
            time_s, ok = 0.0, 1.0
        elif bad[-1] == len(t) - 1:
            time_s, ok = float("nan"), 0.0
        else:
            time_s, ok = float(t[bad[-1] + 1] - t_event), 1.0
        out[f"recovery{suffix}_s"], out[f"recovered{suffix}"] = time_s, ok
    return out


def derivative_errors(model_xdot: np.ndarray, true_xdot: np.ndarray, vel: slice,
                      omega: slice) -> dict[str, float]:
    """A model's error in the state derivative along a flight's states and inputs (#16: the
    open-loop error of one step, where the plant's true derivative is known).

    Args:
        model_xdot, true_xdot: (K, nx) the model's and the plant's derivative at the same
            (x_k, u_k); vel, omega: the velocity and body-rate components.
    Returns:
        vel_dot_rmse (m/s^2) and omega_dot_rmse (rad/s^2): RMS over k of the error's norm.
    """
    err = np.asarray(model_xdot, float) - np.asarray(true_xdot, float)
    return {"vel_dot_rmse": float(np.sqrt(np.mean(np.sum(err[:, vel] ** 2, axis=1)))),
            "omega_dot_rmse": float(np.sqrt(np.mean(np.sum(err[:, omega] ** 2, axis=1))))}
