"""Table I per protocol (model, draw, budget) from hand-made study tables."""

from __future__ import annotations

import pandas as pd
import pytest

from reports.table1 import table1, table1_variants
from reports.tables import Study
from reports.text import table1_protocol_rows

pytestmark = pytest.mark.unit


def _sample() -> Study:
    rows, jobs = [], []
    for k, (draw, budget, dtw) in enumerate([("strided", "epochs", 0.5), ("prefix", "epochs", 0.9),
                                             ("strided", "steps", 0.3)]):
        for r in (3.0, 4.0):
            job = f"j{k}{r}"
            jobs.append({"job": job, "order": k, "status": "ok", "model": "kp"})
            for metric, value in (("dtw_3d", dtw), ("train_seconds", 10.0 + k)):
                rows.append({"job": job, "model": "kp", "job_model": "kp", "traj": "circle",
                             "radius": r, "speed": 1.0, "seed": 0, "data_fraction": 0.0625,
                             "subsample": draw, "budget": budget, "metric": metric,
                             "value": value})
    return Study("sample", pd.DataFrame(jobs), pd.DataFrame(rows))


def _closed() -> Study:
    rows = [{"job": f"n{r}", "model": "nominal", "job_model": "nominal", "traj": "circle",
             "radius": r, "speed": 1.0, "seed": 0, "data_fraction": 1.0, "metric": "dtw_3d",
             "value": 1.0} for r in (3.0, 4.0)]
    return Study("closed", pd.DataFrame({"status": ["ok"]}), pd.DataFrame(rows))


def test_each_protocol_gets_its_own_table_in_the_sweeps_order():
    sample, closed = _sample(), _closed()
    variants = table1_variants(sample)
    assert variants == [("kp", "strided", "epochs"), ("kp", "prefix", "epochs"),
                        ("kp", "strided", "steps")]
    prefix = table1(sample, closed, variant=variants[1])
    assert prefix.iloc[0]["r3"] == pytest.approx(90.0) and prefix.iloc[0]["train_s"] == 11.0
    assert pd.isna(prefix.iloc[1]["r3"])  # 1/8: no run, never filled in
    rows = table1_protocol_rows([("s", v, table1(sample, closed, variant=v)) for v in variants],
                                lambda m: m.upper())
    assert rows[2].startswith("| paper | not stated")
    assert any(r.startswith("| KP | every 1/f-th pair | same gradient steps | 3 m | 30.0")
               for r in rows)
    assert any(r.startswith("| KP | first fraction of each flight | same epochs | 4 m | 90.0")
               for r in rows)


def test_tables_of_an_older_run_without_protocol_columns_are_one_variant():
    sample = _sample()
    old = Study("old", sample.jobs, sample.metrics.drop(columns=["subsample", "budget"]))
    assert table1_variants(old) == [("kp", "", "")]
    assert table1(old, _closed(), variant=("kp", "", "")).iloc[0]["r3_n"] == 3  # all 3 jobs


def test_error_split_is_per_model_and_speed_in_cm_from_its_own_flights():
    from reports.tables import error_split

    rows = []
    for job, model, speed, along in (("a", "nominal", 1.0, 0.05), ("b", "kp", 1.0, 0.01),
                                     ("c", "kp", 1.0, 0.03), ("d", "kp", 0.5, 0.02)):
        for metric, v in (("rmse", 0.1), ("rmse_along", along), ("rmse_cross", 0.004)):
            rows.append({"job": job, "model": model, "job_model": model, "speed": speed,
                         "metric": metric, "value": v})
    rows.append({"job": "b", "model": "nominal", "job_model": "kp", "speed": 1.0,
                 "metric": "rmse_along", "value": 9.0})  # another model's row: left out
    split = error_split(Study("cl", pd.DataFrame(), pd.DataFrame(rows))).set_index(
        ["model", "speed"])
    assert split.loc[("kp", 1.0), "rmse_along"] == pytest.approx(2.0)
    assert split.loc[("nominal", 1.0), "rmse_along"] == pytest.approx(5.0)
    assert split.loc[("kp", 0.5), "rmse_cross"] == pytest.approx(0.4)
    assert error_split(Study("old", pd.DataFrame(), pd.DataFrame(rows[:1]))).empty
