"""The generalisation section (reports/generalisation.py) on hand-made tables: the share of
cells that beat nominal, with its interval; the per-family verdict against #14's target;
the split by drag; and the share statistic itself."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reports import generalisation, stats
from reports.tables import Study, display

pytestmark = pytest.mark.unit

CELLS = [(r, v) for r in (3.0, 6.0) for v in (0.5, 1.0, 1.75)]
# closed-loop DTW and RMSE of each model (nominal's is 1): per family, per drag
RATIO = {"linear_quadratic": {"kp": {"circle": 0.4, "helix": 0.3},
                              "k": {"circle": 0.2, "helix": 1.6}},
         "paper_closest": {"kp": {"circle": 0.8, "helix": 0.6},
                           "k": {"circle": 0.3, "helix": 0.45}}}


def _job(drag: str, model: str, family: str, radius: float, speed: float, seed: int,
         order: int) -> dict:
    job = (f"drag={drag},model={model},radius={radius:g},seed={seed},speed={speed:g},"
           f"traj={family}")
    return {"job": job, "status": "ok", "model": model, "traj": family, "radius": radius,
            "speed": speed, "seed": seed, "order": order, "overrides": job.replace(",", " "),
            "label": model, "mpc_label": model, "colour": None,
            "recipe": "paper" if model == "kp" else None, "differs": None, "protocol": "",
            "drag": drag, "drag_params": ""}


def _closed(ratio: dict = RATIO, name: str = "generalisation",
            section: str = generalisation.SECTION, seeds: tuple = (0, 1, 2), **meta) -> Study:
    """A closed-loop study whose model m flies ratio[drag][m][family] x (1 + 0.01 seed)
    times nominal's DTW and RMSE in every cell."""
    jobs, rows = [], []
    for drag, models in ratio.items():
        for family in ("circle", "helix"):
            for radius, speed in CELLS:
                for model, seeds_of in (("nominal", (0,)), *((m, seeds) for m in models)):
                    for seed in seeds_of:
                        job = _job(drag, model, family, radius, speed, seed, len(jobs))
                        jobs.append(job)
                        value = 1.0 if model == "nominal" else models[model][family]
                        value *= 1.0 + 0.01 * seed
                        cell = {"job": job["job"], "model": model, "job_model": model,
                                "traj": family, "radius": radius, "speed": speed,
                                "seed": seed, "data_fraction": 1.0}
                        rows += [{**cell, "metric": metric, "value": value}
                                 for metric in ("dtw_3d", "rmse")]
                        if model != "nominal":
                            rows.append({**cell, "metric": "out_of_envelope",
                                         "value": 0.0 if family == "circle" else 1.0})
    meta = {"baseline": "nominal", "section": section, **meta}
    return Study(name, pd.DataFrame(jobs), pd.DataFrame(rows), meta=meta)


def test_trust_table_per_family_and_drag(tmp_path):
    closed = _closed()
    linear = generalisation.where_override(closed, "drag", "linear_quadratic")
    table = generalisation.trust(linear, normalise=True).set_index(["model", "family"])
    assert table.loc[("k", "circle"), "share"].value == 100.0
    assert table.loc[("k", "helix"), "share"].value == 0.0  # worse than nominal everywhere
    assert table.loc[("k", "helix"), "dtw"] == pytest.approx(1.6 * 1.01)
    assert table.loc[("k", "helix"), "envelope"] == 1.0
    assert generalisation.verdict(table.reset_index(), "kp").startswith("<= 0.5")
    assert generalisation.verdict(table.reset_index(), "k") == "above 0.5 (DTW or RMSE) on helix"
    drawn = []
    lines = generalisation.section(Study("o", pd.DataFrame(columns=["status", "model",
                                                                     "seed"]), pd.DataFrame()),
                                   closed, tmp_path, display([closed]),
                                   lambda *a, **k: drawn.append(a[2]))
    text = "\n".join(lines)
    assert "### Closed loop, `drag=linear_quadratic`" in text
    assert "### Closed loop, `drag=paper_closest`" in text and "helix (3-D)" in text
    assert len(drawn) == 2  # one heat map per drag
    paper = text.split("`drag=paper_closest`")[1]
    assert "| k | 100 % [100, 100] · 0.30 / 0.30 · 0.00" in paper  # the circle cell


def test_share_below_counts_cells_by_their_median_and_gives_an_interval():
    e = stats.share_below([[0.5, 0.6, 2.0], [2.0, 3.0, 0.1], [0.9], [np.nan]])
    assert e.value == pytest.approx(200 / 3) and e.cells == 3  # the NaN cell is left out
    assert 0.0 <= e.lo <= e.value <= e.hi <= 100.0
    assert e.p_better == pytest.approx((2 / 3 + 1 / 3 + 1.0) / 3)
    assert not stats.share_below([[np.nan]]).finite


def test_by_speed_rows_take_the_median_over_families_and_radii():
    closed = generalisation.where_override(_closed(), "drag", "linear_quadratic")
    values = generalisation.learned_cells(closed, True)
    rows = generalisation.speed_rows(closed, True, values, display([closed]))
    assert rows[0] == "| model | 0.5 | 1 | 1.75 |"
    # k: circle 0.2 and helix 1.6 (x 1.01, the median seed) in two radii each -> 0.909
    assert "| k | 0.91 / 0.91 | 0.91 / 0.91 | 0.91 / 0.91 |" in rows


def test_leave_one_family_out_rows_give_what_seeing_a_shape_is_worth():
    ratio = {"linear_quadratic": {"k": {"circle": 0.4, "helix": 0.8},
                                  "kl": {"circle": 0.2, "helix": 0.4},
                                  "ks": {"circle": 0.1, "helix": 0.4}}}
    lofo = _closed(ratio, "generalisation_lofo", generalisation.LOFO_SECTION, (0,),
                   rival="ks", primary="kl")
    text = "\n".join(generalisation.lofo_section(lofo, display([lofo])))
    assert "Seeds: 0 (one: the intervals are over cells only)" in text
    # circle: ks 0.1 vs kl 0.2 -> 50 %; kl 0.2 vs k 0.4 -> 50 % (every cell alike: no spread)
    assert "| circle | 0.40 / 0.40 | 0.20 / 0.20 | 0.10 / 0.10 | 50.0 % [50.0, 50.0] | " \
           "50.0 % [50.0, 50.0] |" in text
    assert "| helix | 0.80 / 0.80 | 0.40 / 0.40 | 0.40 / 0.40 | 0.0 % [0.0, 0.0] |" in text


def test_coverage_counts_evaluation_samples_outside_the_training_bins():
    from reports import coverage

    edges = [(-1.0, 0.0), (0.0, 1.0), (1.0, 2.0)]
    train = pd.DataFrame([{"model": "k", "variable": "vz", "lo": lo, "hi": hi, "share": s}
                          for (lo, hi), s in zip(edges, (0.0, 1.0, 0.0))])
    flights = pd.DataFrame([{"variable": "vz", "lo": lo, "hi": hi, "share": s}
                            for (lo, hi), s in zip(edges, (0.25, 0.5, 0.25))])
    gaps = coverage.uncovered(train, flights)
    assert gaps.to_dict("records") == [{"model": "k", "variable": "vz", "uncovered": 50.0}]


def test_models_trained_on_the_same_flights_share_one_histogram():
    from reports import coverage

    one = [{"variable": "vz", "lo": 0.0, "hi": 1.0, "share": 1.0}]
    other = [{"variable": "vz", "lo": 0.0, "hi": 1.0, "share": 0.0}]
    hist = pd.DataFrame([{**r, "model": m} for m, rows in (("gp", one), ("k", other),
                                                           ("kp", one)) for r in rows])
    groups = coverage.same_data(hist)
    assert [models for models, _ in groups] == [["gp", "kp"], ["k"]]


def test_training_histograms_take_the_first_seed_of_a_job_that_trained_several(tmp_path):
    """train_models trains a model's seeds in one job: its coverage.parquet holds a
    histogram per seed, of which the report shows the first seed's, once."""
    from reports import coverage

    bins = pd.DataFrame({"variable": ["vx", "vx"], "lo": [0.0, 1.0], "hi": [1.0, 2.0]})
    (tmp_path / "model=knode").mkdir()
    pd.concat([bins.assign(model="knode", seed=s, share=[0.1 * (s + 1), 1 - 0.1 * (s + 1)])
               for s in (2, 0, 1)]).to_parquet(tmp_path / "model=knode" / "coverage.parquet")
    jobs = pd.DataFrame({"job": ["model=knode"], "status": ["ok"], "model": ["knode"],
                         "seed": [0]})
    hist = coverage.training_histograms(Study("train_models", jobs, pd.DataFrame(), tmp_path))
    assert hist[["variable", "lo", "hi"]].duplicated().sum() == 0
    assert hist["share"].tolist() == pytest.approx([0.1, 0.9])
