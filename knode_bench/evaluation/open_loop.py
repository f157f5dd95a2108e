"""Open-loop prediction (paper Sec. III-E, IV-B): models predict a recorded flight.

Protocol. The true plant flies the reference under nominal MPC; its 2 ms states and the
applied inputs are recorded. Each model then predicts the positions from the true state at
the start of every window of ``window`` seconds, integrating its own dynamics with the
recorded inputs (RK4 at the 2 ms sampling interval, inputs held per sample), and is
re-initialised from the true state at the next window. ``window=None`` is one prediction
over the whole flight. The default window is the MPC's horizon, 1 s: the prediction the
controller relies on. Metrics compare the concatenated predicted positions with the true
positions: 3-D DTW (resampled every dtw_dt), RMSE and the final error per window.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from knode_bench.evaluation.metrics import tracking_metrics
from knode_bench.evaluation.rollout import stepper
from knode_bench.integrators import rk4_step
from knode_bench.models.base import DynamicsModel


@dataclass(frozen=True)
class Prediction:
    """t (M,), predicted states x_pred (M, 12) and the true ones x_true (M, 12)."""

    t: np.ndarray
    x_pred: np.ndarray
    x_true: np.ndarray
    window_starts: np.ndarray


def predict_recorded(model: DynamicsModel, t: np.ndarray, x: np.ndarray, u: np.ndarray,
                     window: Optional[float], compiled: bool = True) -> Prediction:
    """Predict the recorded flight (t (M,), x (M, 12), u (M, 4) ZOH) window by window.

    All windows are integrated at once as a batch, one RK4 step per sample: compiled
    (:mod:`knode_bench.evaluation.rollout`; equal to numpy to rounding) unless ``compiled``
    is False or no C compiler is available, then numpy.
    """
    dt = float(np.median(np.diff(t)))
    m = len(t)
    per = m if window is None else max(1, int(round(window / dt)))
    starts = np.arange(0, m, per)
    n_win = len(starts)
    steps = np.arange(per)
    idx = starts[:, None] + steps[None, :]  # (n_win, per) sample index of each prediction
    valid = idx < m
    idx_c = np.minimum(idx, m - 1)
    state = x[starts].copy()  # (n_win, 12)
    pred = np.empty((n_win, per, x.shape[1]))
    pred[:, 0] = state
    fast = stepper(model, dt, n_win) if compiled else None
    if fast is None:
        f = model.xdot
        fast = lambda xs, us: rk4_step(f, xs, us, dt)  # noqa: E731
    for k in range(1, per):
        state = fast(state, u[idx_c[:, k - 1]])
        pred[:, k] = state
    flat = pred.reshape(-1, x.shape[1])[valid.reshape(-1)]
    return Prediction(t=t, x_pred=flat, x_true=x, window_starts=starts)


def score_models(models, t: np.ndarray, x: np.ndarray, u: np.ndarray, window: Optional[float],
                 dtw_dt: float, pos: slice = slice(0, 3),
                 known: Optional[dict[str, dict[str, float]]] = None
                 ) -> dict[str, dict[str, float]]:
    """Tracking metrics of each model's prediction of the recorded flight, by model name.

    ``models`` must hold one named "nominal": every model's DTW and RMSE are also given
    divided by nominal's (``*_vs_nominal``). ``pos``: the position slice of the state.
    ``known``: metrics of some models already scored on this flight (same window and
    dtw_dt), by name; those models are not predicted again.
    """
    results = {}
    for m in models:
        if known and m.name in known:
            results[m.name] = dict(known[m.name])
            continue
        pred = predict_recorded(m, t, x, u, window)
        results[m.name] = tracking_metrics(pred.t, pred.x_pred[:, pos], pred.x_true[:, pos],
                                           dtw_dt)
    base = results["nominal"]
    for metrics in results.values():
        for key in ("dtw_3d", "dtw_planar", "rmse"):
            metrics[f"{key}_vs_nominal"] = metrics[key] / base[key]
    return results
