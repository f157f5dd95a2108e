"""The motor-lag sections (reports/motors.py) on hand-made tables: the lag table, the
shipped-lag cells against the reference, the mismatch ratios and the KNODE improvements."""

from __future__ import annotations

import pandas as pd
import pytest

from reports import figures, motors
from reports.tables import Study, display

pytestmark = pytest.mark.unit


def _study(name: str, section: str, runs, meta=None) -> Study:
    """runs: (job overrides dict, model, traj, radius, speed, seed, rmse, diverged)."""
    jobs, rows = [], []
    for k, (over, model, traj, radius, speed, seed, rmse, div) in enumerate(runs):
        job = ",".join(f"{key}={val}" for key, val in sorted({
            **over, "model": model, "traj": traj, "speed": speed, "seed": seed}.items()))
        jobs.append({"job": job, "status": "ok", "model": model, "traj": traj, "radius": radius,
                     "speed": speed, "seed": seed, "order": k, "label": model,
                     "mpc_label": model, "colour": None})
        rows += [{"job": job, "model": model, "job_model": model, "traj": traj, "radius": radius,
                  "speed": speed, "seed": seed, "data_fraction": 1.0, "metric": m, "value": v}
                 for m, v in (("rmse", rmse), ("max_error", 2 * rmse), ("diverged", div))]
    return Study(name, pd.DataFrame(jobs), pd.DataFrame(rows), None,
                 {"section": section, "title": name, **(meta or {})})


def test_lag_table_and_matched_divergences(tmp_path):
    runs = []
    for tau in (0.03, 0.072):
        for mpc, rmse, div in (("none", 0.02 if tau < 0.04 else 3.0, float(tau > 0.04)),
                               ("first_order", 0.025, 0.0)):
            for traj in ("circle", "lemniscate"):
                runs.append(({"vehicle.motor_tau": tau, "mpc.motor": mpc}, "nominal", traj, 4.0,
                             1.0, 0, rmse, div))
    st = _study("rotorpy_lag", motors.LAG_SECTION, runs)
    text = "\n".join(motors.lag_section(st, display([st]), tmp_path, figures.lag_curves))
    assert (tmp_path / "motor_lag.png").stat().st_size > 0 and "figures/motor_lag.png" in text
    assert "| 0.07 | 300.00, 2/2 | 2.50, 0/2 |" in text and "| 0.03 | 2.00, 0/2 | 2.50, 0/2 |" in text
    assert "0 of 4 diverged (met)" in text


def test_shipped_cells_against_the_reference():
    cells = [(p, t, r, s) for p in ("rotorpy", "rotorpy_brushless") for t in ("circle",)
             for r in (3.0, 4.0) for s in (0.5, 1.5)]
    shipped = _study("rotorpy_shipped", motors.SHIPPED_SECTION,
                     [({"plant": p}, "nominal", t, r, s, 0, 0.03, 0.0) for p, t, r, s in cells])
    ref = _study("rotorpy_shipped_reference", motors.REFERENCE_SECTION,
                 [({"plant": p}, "nominal", t, r, s, 0, 0.02, 0.0) for p, t, r, s in cells])
    text = "\n".join(motors.shipped_section(shipped, ref))
    assert "| rotorpy_brushless | circle | 4 | 1.5 | 3.00 | 2.00 | 1.50 | 0/1 |" in text
    assert "the largest ratio 1.50 (met)" in text
    worse = _study("rotorpy_shipped", motors.SHIPPED_SECTION,
                   [({"plant": p}, "nominal", t, r, s, 0, 0.05, 0.0) for p, t, r, s in cells])
    assert "(not met)" in "\n".join(motors.shipped_section(worse, ref))


def test_mismatch_ratio_to_matched():
    runs = [({"vehicle.motor_tau": 0.03, "mpc.motor.tau_scale": sc}, "nominal", t, 4.0, s, 0,
             0.02 * (3.0 if sc == 2.0 else 1.0), 0.0)
            for sc in (0.5, 1.0, 2.0) for t in ("circle", "lemniscate") for s in (0.5, 1.5)]
    st = _study("rotorpy_motor_mismatch", motors.MISMATCH_SECTION, runs)
    text = "\n".join(motors.mismatch_section(st, display([st])))
    assert "| nominal | 0.030 | 2.0 | 3.00 [3.00, 3.00] | 0/4 |" in text
    assert "| nominal | 0.030 | 0.5 | 1.00 [1.00, 1.00] | 0/4 |" in text


def test_knode_improvements_with_intervals():
    runs = []
    for mpc in ("none", "first_order"):
        for model, rmse in (("nominal", 0.03), ("knode_rotorpy", 0.01 if mpc == "first_order"
                                                 else 0.02)):
            for t in ("circle", "lemniscate"):
                for s in (0.5, 1.5):
                    for seed in ((0,) if model == "nominal" else (0, 1, 2)):
                        runs.append(({"vehicle.motor_tau": 0.03, "mpc.motor": mpc}, model, t,
                                     4.0, s, seed, rmse * (1 + 0.01 * seed), 0.0))
    st = _study("rotorpy_motor_knode", motors.KNODE_SECTION, runs,
                {"primary": "knode_rotorpy", "baseline": "nominal"})
    text = "\n".join(motors.knode_section(st, display([st])))
    assert "motor-aware knode_rotorpy: against motor-aware nominal MPC 66.3 %" in text
    assert "against the 12-state knode_rotorpy 50.0 %" in text and "(both fly)" in text
