"""The real-flights section from synthetic study tables: the computed sentences, the table
beside the published rows, the figure, and the line when the study did not run."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from reports import figures, real_flights
from reports.tables import Display, Study

pytestmark = pytest.mark.unit

PUB = {"source": "Peer 2026 (published)", "horizons": [1, 10, 50],
       "rows": {"naive (hold)": {"position": [0.01, 0.1, 0.5, 10.0],
                                 "velocity": [0.02, 0.2, 1.0, 20.0],
                                 "rotation": [0.005, 0.05, 0.2, 5.0],
                                 "body_rate": [0.1, 0.3, 0.8, 25.0]},
                "physics": {"position": [0.001, 0.01, 0.1, 2.0],
                            "velocity": [0.01, 0.05, 0.5, 10.0],
                            "rotation": [0.001, 0.02, 0.2, 5.0],
                            "body_rate": [0.1, 0.3, 0.8, 25.0]}}}


def _rows(model: str, scale: dict, rates_from=None, split="test", seed=0) -> list[dict]:
    rows = []
    ids = {"model": model, "job_model": model, "split": split, "seed": seed}
    for error in real_flights.ERRORS:
        curve = np.linspace(0.1, 1.0, 50) * scale[error]
        if error == "body_rate" and rates_from is not None:
            curve = rates_from
        flight = "melon_20251017_run1" if split == "test" else "square_20251017_run5"
        for traj in ("all", flight):
            rows += [{**ids, "traj": traj, "metric": f"mae_{error}",
                      "horizon": h + 1, "value": float(v), "lo": 0.9 * v, "hi": 1.1 * v}
                     for h, v in enumerate(curve)]
            rows.append({**ids, "traj": traj, "metric": f"mae_{error}_sum", "horizon": None,
                         "value": float(curve.sum()), "lo": 0.9 * curve.sum(),
                         "hi": 1.1 * curve.sum()})
    return rows


def study() -> Study:
    rates = np.linspace(0.1, 1.0, 50) * 0.8
    hold = _rows("hold", {"position": 0.5, "velocity": 1.0, "rotation": 0.2,
                          "body_rate": 0.8})
    held = _rows("physics_rates_held", {"position": 0.1, "velocity": 0.5, "rotation": 0.2,
                                        "body_rate": 0.8}, rates)
    # a learned model, two seeds: best on the validation flights, and on the test flights
    # better than the published rows at h = 50 (0.05 m against 0.1)
    learned = [r for seed in (0, 1) for split in ("val", "test") for r in _rows(
        "knode_x", {"position": 0.05 + 0.01 * seed, "velocity": 0.3, "rotation": 0.1,
                    "body_rate": 0.5}, split=split, seed=seed)]
    hold += _rows("hold", {"position": 0.5, "velocity": 1.0, "rotation": 0.2,
                           "body_rate": 0.8}, split="val")
    facts = [{"model": "hold", "job_model": "hold", "traj": f"f{i}", "metric": m,
              "horizon": None, "value": v}
             for i in range(3) for m, v in (("data_imu_lag", i - 1), ("data_imu_lag_peak", 0.5),
                                            ("data_repeats_row_pct", 1.0 + 10 * i),
                                            ("data_repeats_state_pct", 1.0),
                                            ("data_repeats_motors_pct", 2.0),
                                            ("data_repeats_commands_pct", 3.0))]
    metrics = pd.DataFrame(hold + held + learned + facts)
    metrics["horizon"] = metrics["horizon"].astype("Int64")
    jobs = pd.DataFrame({"model": ["hold", "physics_rates_held", "knode_x"],
                         "status": ["ok"] * 3, "order": [0, 1, 2], "seed": [0, 0, 0]})
    return Study("real_flights", jobs, metrics,
                 meta={"section": "real_flights", "title": "Real flights",
                       "published": json.dumps(PUB)})


def test_section_computes_its_checks_and_draws(tmp_path):
    show = Display({"hold": "hold"}, {}, {})
    lines = real_flights.section(study(), tmp_path, show, figures.horizon_curves)
    text = "\n".join(lines)
    # hold at h = 1: 0.05 m against the published 0.01 m: 400 % off
    assert "differs from the published naive row by at most 400.0 %" in text
    assert "the target is 10 %: not met" in text
    assert "equal our hold row's exactly" in text
    assert "| naive (hold), Peer 2026 (published) | 0.0100 | 0.1000 | 0.5000 | 10.00 |" in text
    assert "| hold (ours) | 0.0500 [0.0450, 0.0550] | 0.1327 [0.1194, 0.1459]" in text
    assert "imu_lag): -1 to 1 samples" in text and "whole rows 1.0-21.0 %" in text
    assert "no KNODE model in the paper's recipe" in text
    # the learned model: chosen on validation, the median of its seeds, beside the published
    assert "validation flights (summed position and velocity MAE over the hold row's): " \
           "**knode_x**" in text
    assert "| knode_x (ours, 2 seeds) | 0.0055 [0.0045, 0.0066]" in text
    assert "Position, h = 50: ours 0.055 [0.045, 0.066] against the best published row " \
           "(physics) 0.1: better, the interval clear of it." in text
    assert "Against both of our physics rows at every h >= 10" in text
    # the per-flight table: the test flights only (the val rows name a flight too)
    assert "| model | melon_run1 |" in text and "square_run5" not in text
    assert (tmp_path / "real_flights_horizon.png").stat().st_size > 10_000


def test_a_study_that_did_not_run_says_why(tmp_path):
    empty = Study("real_flights", pd.DataFrame(columns=["status", "model", "seed"]),
                  pd.DataFrame(), meta={"section": "real_flights"})
    lines = real_flights.section(empty, tmp_path, Display({}, {}, {}), figures.horizon_curves,
                                 absent="the flights not found at /x")
    assert any("Not run here: the flights not found at /x" in line for line in lines)
