"""Tables are written atomically and in long form; metrics are pure functions."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from tslearn.metrics import dtw

from knode_bench.evaluation.metrics import dtw_distance, tracking_metrics
from knode_bench.records.tables import metrics_frame, write_parquet

pytestmark = pytest.mark.unit


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    path = tmp_path / "t.parquet"
    write_parquet(pd.DataFrame({"a": [1]}), path)
    write_parquet(pd.DataFrame({"a": [2, 3]}), path)
    assert pd.read_parquet(path).a.tolist() == [2, 3]
    assert [p.name for p in tmp_path.iterdir()] == ["t.parquet"]


def test_metrics_frame_needs_identity():
    ids = dict(run_id="r", task="t", model="m", traj="c", radius=1.0, speed=1.0, plant="p", seed=0)
    df = metrics_frame(ids, {"a": 1.0, "b": 2.0})
    assert len(df) == 2 and set(df.metric) == {"a", "b"}
    with pytest.raises(ValueError, match="seed"):
        metrics_frame({k: v for k, v in ids.items() if k != "seed"}, {"a": 1.0})


def test_dtw_equals_tslearn(rng):
    for n, m in [(1, 1), (3, 9), (40, 25), (200, 260)]:
        a, b = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
        assert dtw_distance(a, b) == pytest.approx(dtw(a, b), rel=1e-12)


def test_tracking_metrics_of_a_shifted_path():
    t = np.linspace(0, 10, 5001)
    ref = np.column_stack([np.cos(t), np.sin(t), np.ones_like(t)])
    flown = ref + np.array([0.0, 0.0, 0.1])
    m = tracking_metrics(t, flown, ref, dtw_dt=0.01)
    assert m["rmse"] == pytest.approx(0.1) and m["max_error"] == pytest.approx(0.1)
    assert m["dtw_planar"] == pytest.approx(0.0, abs=1e-12)
    assert m["dtw_3d"] == pytest.approx(0.1 * np.sqrt(1001), rel=1e-6)


def test_per_sample_dtw_does_not_grow_with_duration_or_sampling():
    def offset(seconds: float, dtw_dt: float) -> dict:
        t = np.linspace(0, seconds, int(500 * seconds) + 1)
        ref = np.column_stack([np.cos(t), np.sin(t), np.ones_like(t)])
        return tracking_metrics(t, ref + np.array([0.0, 0.0, 0.1]), ref, dtw_dt=dtw_dt)

    runs = [offset(10, 0.01), offset(20, 0.01), offset(10, 0.005)]
    assert runs[1]["dtw_3d"] == pytest.approx(runs[0]["dtw_3d"] * np.sqrt(2001 / 1001))
    for m in runs:  # a constant 10 cm offset: 10 cm per sample, whatever K is
        assert m["dtw_3d_per_sample"] == pytest.approx(0.1, rel=1e-9)
        assert m["dtw_planar_per_sample"] == pytest.approx(0.0, abs=1e-12)
    a, b = runs[0], offset(10, 0.01)
    assert a["dtw_3d"] / b["dtw_3d"] == a["dtw_3d_per_sample"] / b["dtw_3d_per_sample"]


def test_a_lagging_flight_is_along_track_error_and_an_offset_one_cross_track():
    t = np.linspace(0, 10, 5001)
    circle = lambda s: np.column_stack([3 * np.cos(s), 3 * np.sin(s), np.ones_like(s)])
    ref = circle(t / 3)  # 1 m/s on a 3 m circle
    lag = tracking_metrics(t, circle((t - 0.05) / 3), ref)  # 5 cm behind, on the path
    assert lag["rmse_along"] == pytest.approx(0.05, rel=1e-3)
    assert lag["rmse_cross"] < 1e-3 and lag["dtw_planar"] < 0.1 * lag["rmse"] * np.sqrt(1001)
    wide = tracking_metrics(t, ref * np.array([1.02, 1.02, 1.0]), ref)  # 6 cm outside
    assert wide["rmse_cross"] == pytest.approx(0.06, rel=1e-3) and wide["rmse_along"] < 1e-3
    for m in (lag, wide):
        assert m["rmse"] ** 2 == pytest.approx(m["rmse_along"] ** 2 + m["rmse_cross"] ** 2)
    hover = tracking_metrics(t[:10], np.zeros((10, 3)) + 0.1, np.zeros((10, 3)))
    assert hover["rmse_along"] == 0.0 and hover["rmse_cross"] == pytest.approx(np.sqrt(0.03))


def test_progress_in_a_log_is_whole_lines():
    import io

    from knode_bench.records.progress import Progress

    out = io.StringIO()  # not a terminal
    progress = Progress("train", stream=out, log_every=0.0)
    for k in range(1, 4):
        progress(k, 3, "loss 1e-3")
    assert out.getvalue().splitlines() == [f"[train] {k}/3 ({100 * k / 3:.0f}%) loss 1e-3"
                                           for k in range(1, 4)]
    assert "\r" not in out.getvalue()
