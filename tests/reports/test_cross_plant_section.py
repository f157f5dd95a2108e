"""The cross-plant section (reports/cross_plant.py) on hand-made tables: ratios to nominal
per cell and the share of the improvement that survives the transfer."""

from __future__ import annotations

import pandas as pd
import pytest

from reports import cross_plant
from reports.tables import Study, display

pytestmark = pytest.mark.unit

RMSE = {"nominal": 0.10, "knode_sim": 0.06, "knode": 0.02}  # m, every cell


def _study() -> Study:
    jobs, rows, order = [], [], 0
    for traj in ("circle", "lemniscate"):
        for speed in (0.5, 1.5):
            for model, rmse in RMSE.items():
                for seed in ((0,) if model == "nominal" else (0, 1, 2)):
                    job = f"model={model},seed={seed},speed={speed},traj={traj}"
                    jobs.append({"job": job, "status": "ok", "model": model, "traj": traj,
                                 "radius": 4.0, "speed": speed, "seed": seed, "order": order,
                                 "label": model, "mpc_label": model, "colour": None})
                    order += 1
                    values = {"rmse": rmse * (1 + 0.01 * seed), "diverged": 0.0,
                              "vel_dot_rmse": 0.5 if model == "nominal" else 0.1}
                    rows += [{"job": job, "model": model, "job_model": model, "traj": traj,
                              "radius": 4.0, "speed": speed, "seed": seed, "data_fraction": 1.0,
                              "metric": k, "value": v} for k, v in values.items()]
    meta = {"section": cross_plant.SECTION, "baseline": "nominal", "primary": "knode_sim",
            "rival": "knode", "title": "Cross-plant transfer"}
    return Study("cross_plant", pd.DataFrame(jobs), pd.DataFrame(rows), None, meta)


def test_transfer_share_and_head_to_head():
    res = cross_plant.transfer(cross_plant.ratio_table(_study(), "nominal"), "knode_sim", "knode")
    assert res["knode"]["gain"] == pytest.approx(100 * (1 - 0.0202 / 0.10), abs=0.1)
    assert res["knode_sim"]["gain"] == pytest.approx(100 * (1 - 0.0606 / 0.10), abs=0.1)
    assert res["kept"] == pytest.approx(100 * res["knode_sim"]["gain"] / res["knode"]["gain"])
    assert res["head"]["gain"] < 0 and res["knode_sim"]["vdot"] == pytest.approx(0.2)


def test_section_text():
    study = _study()
    text = "\n".join(cross_plant.section(study, display([study])))
    assert "| knode_sim | sim_drag (ours) | 0.606 |" in text
    assert "| knode | RotorPy | 0.202 |" in text
    assert "Diverged flights: 0 of 28." in text
    assert "conf/experiment/cross_plant.yaml" in text
