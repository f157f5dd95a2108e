"""Tracking around an in-flight event (evaluation.metrics.event_metrics) on hand-made errors."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.evaluation.metrics import event_metrics

pytestmark = pytest.mark.unit
T = np.arange(0.0, 20.0, 0.05)  # s, control steps


def test_recovery_time_is_when_the_trailing_rms_stays_back():
    err = np.where((T >= 8.0) & (T < 11.0), 0.10, 0.01)  # m: up for 3 s after the event
    m = event_metrics(T, err, 8.0, window_s=1.0, factor=2.0)
    assert m["pre_rmse"] == pytest.approx(0.01)
    assert m["peak_error"] == pytest.approx(0.10)
    # the 1 s trailing RMS is back within 0.02 m once (almost) all of the window is low again
    assert 11.9 - 8.0 <= m["recovery_s"] <= 12.0 - 8.0 + 1e-9 and m["recovered"] == 1.0
    assert m["event_time"] == 8.0 and m["after_s"] == pytest.approx(T[-1] - 8.0)


def test_never_left_and_never_recovered():
    flat = event_metrics(T, np.full_like(T, 0.01), 8.0)
    assert flat["recovery_s"] == 0.0 and flat["recovered"] == 1.0
    stuck = event_metrics(T, np.where(T >= 8.0, 0.05, 0.01), 8.0)
    assert np.isnan(stuck["recovery_s"]) and stuck["recovered"] == 0.0
    assert stuck["post_rmse"] == pytest.approx(0.05)


def test_the_band_has_a_floor_and_the_strict_rule_has_none():
    # 1 mm before the event, 4 mm after it: inside the 5 mm floor, outside 2 x 1 mm
    err = np.where(T >= 12.0, 0.004, np.where(T >= 8.0, 0.05, 0.001))
    m = event_metrics(T, err, 8.0, factor=2.0, floor=0.005)
    assert m["recovered"] == 1.0 and 4.0 <= m["recovery_s"] <= 5.0
    assert m["recovered_strict"] == 0.0 and np.isnan(m["recovery_strict_s"])
    wide = event_metrics(T, np.where(T >= 12.0, 0.015, np.where(T >= 8.0, 0.1, 0.01)), 8.0)
    assert wide["recovery_s"] == wide["recovery_strict_s"]  # 2 x 1 cm is above the floor


def test_derivative_errors():
    from knode_bench.evaluation.metrics import derivative_errors

    true = np.zeros((4, 12))
    model = true.copy()
    model[:, 3:6] = [0.3, 0.4, 0.0]  # |error| 0.5 m/s^2 in v-dot
    model[:, 9:12] = [[2.0, 0, 0], [0, 2.0, 0], [0, 0, 2.0], [0, 0, 2.0]]
    out = derivative_errors(model, true, slice(3, 6), slice(9, 12))
    assert out == {"vel_dot_rmse": pytest.approx(0.5), "omega_dot_rmse": pytest.approx(2.0)}
