"""The online-adaptation section (reports/online.py) on hand-made tables: per-event rows,
censored recovery times, the online-vs-offline comparison and its verdict, and the figure's
curves from the jobs' steps."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reports import online
from reports.tables import Study, display

pytestmark = pytest.mark.unit

# (post-event RMSE m, recovery s or None for not recovered) per event and model
RUNS = {"payload": {"knode": (0.06, None), "knode_online": (0.02, 3.0)},
        "motor_loss": {"knode": (0.05, None), "knode_online": (0.05, None)}}
AFTER_S, EVENT_T = 12.0, 8.0


def _study(root=None) -> Study:
    jobs, rows = [], []
    order = 0
    for event, models in RUNS.items():
        for model, (post, rec) in models.items():
            for traj in ("circle", "lemniscate"):
                for seed in (0, 1, 2):
                    job = f"event={event},model={model},seed={seed},traj={traj}"
                    jobs.append({"job": job, "status": "ok", "model": model, "traj": traj,
                                 "radius": 4.0, "speed": 1.0, "seed": seed, "order": order,
                                 "event": event, "label": model, "mpc_label": model,
                                 "colour": None})
                    order += 1
                    values = {"pre_rmse": 0.002, "post_rmse": post * (1 + 0.01 * seed),
                              "peak_error": 2 * post, "recovered": float(rec is not None),
                              "recovery_s": np.nan if rec is None else rec + 0.1 * seed,
                              "recovered_strict": 0.0, "recovery_strict_s": np.nan,
                              "after_s": AFTER_S, "event_time": EVENT_T,
                              "recovery_factor": 2.0, "recovery_floor": 0.005,
                              "recovery_window_s": 1.0,
                              "update_ms_median": 140.0 if model == "knode_online" else np.nan,
                              "online_updates": 40.0 if model == "knode_online" else np.nan}
                    rows += [{"job": job, "model": model, "job_model": model, "traj": traj,
                              "radius": 4.0, "speed": 1.0, "seed": seed, "data_fraction": 1.0,
                              "metric": k, "value": v} for k, v in values.items()]
    meta = {"section": online.SECTION, "primary": "knode_online", "rival": "knode",
            "title": "Online adaptation"}
    return Study("online_adaptation", pd.DataFrame(jobs), pd.DataFrame(rows), root, meta)


def test_censored_runs_count_as_recovering_at_the_end():
    table = online.event_table(_study())
    stuck = table[(table["event"] == "payload") & (table["model"] == "knode")]
    assert stuck["censored"].all() and (stuck["recovery_s"] == AFTER_S).all()
    ok = table[(table["event"] == "payload") & (table["model"] == "knode_online")]
    assert not ok["censored"].any() and ok["recovery_s"].median() == pytest.approx(3.1)


def test_comparison_and_verdict():
    comp = online.comparison(online.event_table(_study()), "knode_online", "knode").set_index("event")
    pay, mot = comp.loc["payload"], comp.loc["motor_loss"]
    assert pay["rmse_gain"] == pytest.approx(100 * (1 - 0.0202 / 0.0606), abs=0.1)
    assert pay["rmse_lo"] <= pay["rmse_gain"] <= pay["rmse_hi"] and pay["rmse_p"] == 1.0
    assert pay["recovery_gain"] == pytest.approx(100 * (1 - 3.1 / AFTER_S), abs=0.1)
    assert pay["faster"] == "yes" and pay["recovered"] == 6 and pay["rival_recovered"] == 0
    assert mot["faster"] == "no" and mot["recovery_gain"] == 0.0  # neither recovers


def test_pairs_from_the_study_meta():
    study = _study()
    assert online.pairs(study) == [("knode_online", "knode")]
    study.meta["pairs"] = [["knode_online", "knode"], ["knode_rot_online", "knode_rot"]]
    assert online.pairs(study)[1] == ("knode_rot_online", "knode_rot")


def test_section_text_and_figure(tmp_path):
    root = tmp_path / "online_adaptation"
    study = _study(root)
    t = np.arange(0.0, 20.0, 0.05)
    for job in study.jobs["job"]:
        (root / job).mkdir(parents=True)
        err = np.where(t >= EVENT_T, 0.05, 0.002)
        pd.DataFrame({"t": t, "x": err, "y": 0.0, "z": 1.0, "ref_x": 0.0, "ref_y": 0.0,
                      "ref_z": 1.0}).to_parquet(root / job / "steps.parquet")
    drawn = {}

    def plot(curves, path, labels, colours):
        drawn.update(curves)
    lines = "\n".join(online.section(study, tmp_path, display([study]), plot))
    assert "| payload | knode_online | 0.20 | 2.02 |" in lines
    assert ">= 12.0" in lines  # the offline model's censored recovery
    assert "| payload | knode_online | knode | 66.7 % [" in lines
    assert "| yes |" in lines and "| no |" in lines
    assert "within 2x their own pre-event RMS or 0.5 cm" in lines
    assert "| 6/6 | 3.1 | 0/6 |" in lines  # recovered with the floor, not on 2x pre alone
    assert "40 updates per flight, each 140 ms" in lines
    curve = drawn["payload"]["knode"]
    assert curve["tau"].min() == pytest.approx(-online.BEFORE_S)
    np.testing.assert_allclose(curve.loc[curve["tau"] >= 0, "median"], 0.05)


def test_a_lower_median_alone_is_not_a_faster_recovery():
    """Online recovers on one trajectory only: its median recovery is below the offline
    model's censored 12 s, but the interval over cells reaches 0: "median only"."""
    rows = []
    for traj in ("circle", "lemniscate"):
        for seed in (0, 1, 2):
            rows.append({"event": "wind", "model": "knode", "traj": traj, "seed": seed,
                         "post_rmse": 0.08, "recovery_s": AFTER_S, "censored": True})
            ok = traj == "circle"
            rows.append({"event": "wind", "model": "knode_online", "traj": traj, "seed": seed,
                         "post_rmse": 0.03, "recovery_s": 3.0 + seed if ok else AFTER_S,
                         "censored": not ok})
    comp = online.comparison(pd.DataFrame(rows), "knode_online", "knode").iloc[0]
    assert comp["recovery_lo"] <= 0.0 < comp["recovery_gain"]
    assert comp["faster"] == "median only" and comp["recovered"] == 3
