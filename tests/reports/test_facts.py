"""The report's explanations take every number from the tables: facts() from hand-made
train and closed-loop tables, and every explanation text formats with them."""

from __future__ import annotations

import pandas as pd
import pytest

from reports.tables import Study
from reports.text import DIFFERENCES, drag_text, facts, plant_drag

pytestmark = pytest.mark.unit


def _train() -> Study:
    rows = []
    for seed in (0, 1):
        for model, metrics in (("gp", {"data_heading_span_min_deg": 66.3,
                                       "data_heading_span_max_deg": 132.5, "gp_length_scale": 3.4,
                                       "gp_prior_mean": 0.367, "gp_label_std": 0.311}),
                               ("knode_paper", {"data_ramp_share_max": 0.215,
                                                "data_cruise_share": 0.9}),
                               ("knode", {"data_heading_span_min_deg": 400.0,
                                          "data_heading_span_max_deg": 900.0})):
            rows += [{"model": model, "seed": seed, "metric": k, "value": v}
                     for k, v in metrics.items()]
    return Study("train_models", pd.DataFrame({"status": ["ok"]}), pd.DataFrame(rows))


def _closed() -> Study:
    rows = [{"job": f"j{r}", "model": "nominal", "job_model": "nominal", "traj": "circle",
             "radius": r, "speed": 1.0, "seed": 0, "metric": metric, "value": v}
            for r, values in ((2.0, (0.05, 0.04, 0.03)), (7.0, (0.12, 0.06, 0.10)))
            for metric, v in zip(("rmse", "rmse_along", "rmse_cross"), values)]
    return Study("closed", pd.DataFrame({"status": ["ok"]}), pd.DataFrame(rows))


def test_facts_come_from_the_tables_of_the_right_model():
    known = facts(_closed(), "nominal", _train())
    assert known["gp_heading_span"] == "66-132 deg"  # the GP's flights, not knode's
    assert known["knode_heading_span"] == "400-900 deg"
    assert known["paper_ramp_share"] == "22 %" and known["cruise_share"] == "90 %"
    assert known["nominal_rmse_1ms"] == "5.0-12.0 cm" and known["gp_length_scale"] == "3.4"
    assert known["nominal_split_1ms"] == "median along-track 5.0 cm, cross-track 6.5 cm"
    for text in DIFFERENCES.values():
        assert "{" not in text.format(direction="above", **known)


def test_missing_tables_say_not_measured():
    known = facts(_closed(), "nominal", None)
    assert "not measured" in known["gp_heading_span"] and "not measured" in known["paper_ramp_share"]
    for text in DIFFERENCES.values():
        text.format(direction="below", **known)
    assert "not recorded" in known["plant_drag"]  # tables from before the jobs kept it


PAPER_CLOSEST = ('{"fuselage_cd": 0.0105, "rotor_cd": -0.3, "rotor_form": "constant", '
                 '"rotor_k": 0.0}')
OURS = '{"fuselage_cd": 0.0105, "rotor_cd": 0.0, "rotor_form": "linear", "rotor_k": 0.0075}'


def test_drag_text_names_the_form_and_only_its_own_sizes():
    paper = drag_text("paper", "paper_closest", PAPER_CLOSEST)
    assert paper.startswith("`protocol=paper`, `drag=paper_closest`: the paper's constant")
    assert "C_D,rotor = -0.3 m/s^2" in paper and "C_D = 0.0105 kg/m" in paper
    assert "k_rotor" not in paper  # the constant form has no k_rotor
    ours = drag_text("", "linear_quadratic", OURS)
    assert ours.startswith("`drag=linear_quadratic`: a velocity") and "k_rotor = 0.0075 kg/s" in ours
    assert "C_D,rotor" not in ours
    assert "not recorded" in drag_text("", "", "not json")


def test_plant_drag_lists_each_setting_the_ok_jobs_flew_once():
    jobs = pd.DataFrame({"status": ["ok", "ok", "failed", "ok"],
                         "protocol": ["paper", "paper", "", None],
                         "drag": ["paper_closest", "paper_closest", "linear_quadratic", None],
                         "drag_params": [PAPER_CLOSEST, PAPER_CLOSEST, OURS, None]})
    grid = Study("closed_loop_grid", jobs, pd.DataFrame())
    text = plant_drag(grid, grid)
    assert text == drag_text("paper", "paper_closest", PAPER_CLOSEST)  # failed job: not flown
    mixed = jobs.assign(status="ok")
    assert ";" in plant_drag(Study("x", mixed, pd.DataFrame()))  # two settings, both named
