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


def _closed() -> Study:
    jobs, rows = [], []
    for drag, models in RATIO.items():
        for family in ("circle", "helix"):
            for radius, speed in CELLS:
                for model, seeds in (("nominal", (0,)), ("kp", (0, 1, 2)), ("k", (0, 1, 2))):
                    for seed in seeds:
                        job = (f"drag={drag},model={model},radius={radius:g},seed={seed},"
                               f"speed={speed:g},traj={family}")
                        jobs.append({"job": job, "status": "ok", "model": model, "traj": family,
                                     "radius": radius, "speed": speed, "seed": seed,
                                     "order": len(jobs), "overrides": job.replace(",", " "),
                                     "label": model, "mpc_label": model, "colour": None,
                                     "recipe": "paper" if model == "kp" else None,
                                     "differs": None, "protocol": "", "drag": drag,
                                     "drag_params": ""})
                        value = 1.0 if model == "nominal" else models[model][family]
                        value *= 1.0 + 0.01 * seed
                        for metric in ("dtw_3d", "rmse"):
                            rows.append({"job": job, "model": model, "job_model": model,
                                         "traj": family, "radius": radius, "speed": speed,
                                         "seed": seed, "data_fraction": 1.0, "metric": metric,
                                         "value": value})
                        if model != "nominal":
                            rows.append({**rows[-1], "metric": "out_of_envelope",
                                         "value": 0.0 if family == "circle" else 1.0})
    meta = {"baseline": "nominal", "section": generalisation.SECTION}
    return Study("generalisation", pd.DataFrame(jobs), pd.DataFrame(rows), meta=meta)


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
