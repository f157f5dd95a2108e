"""The rotational-uncertainty section (reports/rotational.py) on hand-made tables: ratios
to nominal per level and cell, the improvement's interval and the 'helps at' verdict."""

from __future__ import annotations

import pandas as pd
import pytest

from reports import rotational
from reports.tables import Study, display

pytestmark = pytest.mark.unit

# each model's RMSE / omega-dot / v-dot error as a multiple of nominal's, per level
RATIO = {"com_2mm": {"knode": (1.02, 1.0, 0.1), "knode_rot": (0.3, 0.05, 0.2)},
         "motor_94": {"knode": (0.6, 1.0, 0.1), "knode_rot": (0.4, 0.04, 0.2)}}
NOMINAL = {"rmse": 0.2, "omega_dot_rmse": 40.0, "vel_dot_rmse": 0.5}


def _study() -> Study:
    jobs, rows, order = [], [], 0
    for level, models in RATIO.items():
        for traj in ("circle", "lemniscate"):
            for speed in (0.5, 1.5):
                runs = [("nominal", 0, (1.0, 1.0, 1.0))] + [
                    (m, seed, r) for m, r in models.items() for seed in (0, 1, 2)]
                for model, seed, ratio in runs:
                    job = f"model={model},rotational={level},seed={seed},speed={speed},traj={traj}"
                    jobs.append({"job": job, "status": "ok", "model": model, "traj": traj,
                                 "radius": 4.0, "speed": speed, "seed": seed, "order": order,
                                 "label": model, "mpc_label": model, "colour": None})
                    order += 1
                    jitter = 1 + 0.01 * seed
                    for (name, base), k in zip(NOMINAL.items(), ratio):
                        rows.append({"job": job, "model": model, "job_model": model,
                                     "traj": traj, "radius": 4.0, "speed": speed, "seed": seed,
                                     "data_fraction": 1.0, "metric": name,
                                     "value": base * k * jitter})
    return Study("rotational_uncertainty", pd.DataFrame(jobs), pd.DataFrame(rows), None,
                 {"section": rotational.SECTION, "baseline": "nominal", "rival": "knode",
                  "primary": "knode_rot"})


def test_ratios_and_summary():
    ratios = rotational.ratio_table(_study(), "nominal")
    assert len(ratios) == 2 * 4 * 2 * 3 and set(ratios["model"]) == {"knode", "knode_rot"}
    table = rotational.summary(ratios, ["com_2mm", "motor_94"], ["knode", "knode_rot"])
    row = table[(table.level == "com_2mm") & (table.model == "knode_rot")].iloc[0]
    assert row["rmse"] == pytest.approx(0.303) and row["omega_dot_rmse"] == pytest.approx(0.0505)
    assert row["gain"] == pytest.approx(69.7, abs=0.1) and row["lo"] > 0 and row["p"] == 1.0
    bad = table[(table.level == "com_2mm") & (table.model == "knode")].iloc[0]
    assert bad["hi"] < 0 and bad["p"] == 0.0  # worse than nominal in every run


def test_section_verdict_and_figure(tmp_path):
    drawn = []
    lines = "\n".join(rotational.section(_study(), tmp_path, display([_study()]),
                                         lambda *args: drawn.append(args)))
    assert "| com_2mm | knode_rot | 0.303 | 69.7 [" in lines
    assert "Helps (interval above 0) at: knode: motor_94; knode_rot: com_2mm, motor_94." in lines
    table, levels, models = drawn[0][:3]
    assert levels == ["com_2mm", "motor_94"] and models == ["knode", "knode_rot"]
