"""The gap analysis's verdict (reports/ablation.py) on hand-made ablation tables."""

from __future__ import annotations

import pandas as pd
import pytest

from reports import ablation
from reports.tables import Study, display

pytestmark = pytest.mark.unit

# (traj, radius): three circle cells, two lemniscate cells, one speed
CELLS = [("circle", 2.0), ("circle", 4.0), ("circle", 7.0), ("lemniscate", 2.0),
         ("lemniscate", 4.0)]
# open loop: each model's DTW / nominal's per trajectory; closed loop: DTW (nominal's is 1)
GOOD = {"open": {"gp": {"circle": 0.15, "lemniscate": 0.15},
                 "kp": {"circle": 0.125, "lemniscate": 0.085}},
        "closed": {"nominal": 1.0, "gp": 1.25, "kp": 0.4}}
# the paper's numbers: open 85 / 87.5 % > 80; vs GP 16.7 (19.1); lemniscates 43.3 (45.5);
# closed 60 (60.2) and 68 (67.8)


def _bad() -> dict:
    return {"open": {"gp": {"circle": 0.9, "lemniscate": 0.9},
                     "kp": {"circle": 0.8, "lemniscate": 0.8}},
            "closed": {"nominal": 1.0, "gp": 1.0, "kp": 0.95}}


def _studies(levels: dict) -> tuple[Study, Study]:
    rows = {"open": [], "closed": []}
    jobs = {"open": [], "closed": []}
    for level, spec in levels.items():
        for traj, radius in CELLS:
            for half in ("open", "closed"):
                models = spec[half]
                for model, value in models.items():
                    job = f"ablation={level},model={model},radius={radius:g},seed=0,traj={traj}"
                    recipe = "paper" if model != "nominal" else None
                    jobs[half].append({"job": job, "status": "ok", "model": model, "traj": traj,
                                       "radius": radius, "speed": 1.0, "seed": 0,
                                       "order": len(jobs[half]), "overrides": job.replace(",", " "),
                                       "label": model, "mpc_label": model, "colour": None,
                                       "recipe": recipe, "differs": None})
                    metric, v = (("dtw_3d_vs_nominal", value[traj]) if half == "open"
                                 else ("dtw_3d", value))
                    rows[half].append({"job": job, "model": model, "job_model": model,
                                       "traj": traj, "radius": radius, "speed": 1.0, "seed": 0,
                                       "data_fraction": 1.0, "metric": metric, "value": v})
    meta = {"baseline": "nominal", "rival": "gp", "primary": "kp"}
    return (Study("ol", pd.DataFrame(jobs["open"]), pd.DataFrame(rows["open"]),
                  meta={**meta, "section": ablation.OPEN_SECTION}),
            Study("cl", pd.DataFrame(jobs["closed"]), pd.DataFrame(rows["closed"]),
                  meta={**meta, "section": ablation.SECTION}))


def test_a_level_that_meets_every_claim_is_found():
    ol, cl = _studies({"base": _bad(), "drag_linear": GOOD})
    show = display([ol, cl])
    screened = ablation.screen(ol, cl, show)
    assert [lv.name for lv in screened] == ["base", "drag_linear"]
    good = screened[1]
    assert good.value("open_knode_vs_gp") == pytest.approx(100 * (1 - 0.125 / 0.15))
    assert good.meets_all and not screened[0].meets_all
    closest, hits = ablation.verdict(screened)
    assert hits == [good] and closest is good
    text = "\n".join(ablation.section(ol, cl, show))
    assert "meets every headline claim at `drag_linear`" in text


def test_no_level_is_said_to_meet_the_claims_when_none_does():
    near = _bad()
    near["open"]["gp"] = {"circle": 0.3, "lemniscate": 0.3}  # 70 %: 10 points short of 80
    near["open"]["kp"] = {"circle": 0.25, "lemniscate": 0.25}  # 75 %; 16.7 % over the GP
    ol, cl = _studies({"base": _bad(), "rotor_cd_pos": near})
    show = display([ol, cl])
    closest, hits = ablation.verdict(ablation.screen(ol, cl, show))
    assert hits == [] and closest.name == "rotor_cd_pos"
    assert closest.misses["open_gp_vs_nominal"] == pytest.approx(10.0)
    text = "\n".join(ablation.section(ol, cl, show))
    assert "no level meets every claim. The closest is `rotor_cd_pos`" in text
    assert "meets every headline claim" not in text


def test_a_level_run_in_one_half_borrows_the_other_half_from_base():
    ol, cl = _studies({"base": GOOD})
    _, cl_more = _studies({"base": GOOD, "mpc_unit": _bad()})
    screened = ablation.screen(ol, cl_more, display([ol, cl_more]))
    unit = screened[1]
    assert unit.name == "mpc_unit" and "open_gp_vs_nominal" in unit.borrowed
    assert unit.value("open_gp_vs_nominal") == pytest.approx(85.0)  # base's open loop
    assert unit.value("closed_knode_vs_nominal") == pytest.approx(5.0)  # its own closed loop
    assert ablation.level_of("ablation=mpc_unit,model=gp") == "mpc_unit"
    assert ablation.level_of("model=gp,seed=0") is None


def test_the_factorial_stage_gives_main_effects_and_the_interaction():
    """Four corners with closed-loop KNODE-MPC vs nominal of 5, 20, 10 and 60 %: effect of A
    ((20 - 5) + (60 - 10)) / 2 = 32.5, of B ((10 - 5) + (60 - 20)) / 2 = 22.5, interaction
    (60 - 20) - (10 - 5) = 35 points; the two-factor corner is not a single factor."""
    corners = {"base": 0.95, "a": 0.8, "b": 0.9, "ab": 0.4}
    levels = {}
    for name, kp in corners.items():
        spec = _bad()
        spec["closed"]["kp"] = kp
        levels[name] = spec
    ol, cl = _studies(levels)
    cl = Study(cl.name, cl.jobs, cl.metrics, meta={**cl.meta, "factorial": ["a", "b", "ab"]})
    show = display([ol, cl])
    assert ablation.factorial_levels(cl) == ("a", "b", "ab")
    effects = ablation.factorial_effects(ablation.screen(ol, cl, show), ("a", "b", "ab"))
    assert effects["closed_knode_vs_nominal"] == pytest.approx((32.5, 22.5, 35.0))
    assert effects["open_gp_vs_nominal"] == pytest.approx((0.0, 0.0, 0.0))
    text = "\n".join(ablation.section(ol, cl, show))
    assert "2 x 2 factorial (`base`, `a`, `b`, `ab`)" in text
    assert "| +32.5 | +22.5 | +35.0 |" in text
    moves = text.split("moves each number most")[1].split("\n")[0]
    assert "`ab`" not in moves and "`a`" in moves
    # a design whose corners did not all run gives no factorial
    _, partial = _studies({"base": _bad(), "a": _bad()})
    partial = Study(partial.name, partial.jobs, partial.metrics,
                    meta={**partial.meta, "factorial": ["a", "b", "ab"]})
    assert ablation.factorial_levels(partial) == ()


def test_the_factorial_design_survives_the_study_table(tmp_path):
    """meta.factorial goes through study.parquet (records/studies.py) as a list."""
    import numpy as np

    from knode_bench.records.studies import STUDY_COLUMNS
    from knode_bench.records.tables import write_parquet
    from reports.tables import load_study

    ol, cl = _studies({"base": _bad(), "a": _bad(), "b": _bad(), "ab": _bad()})
    root = tmp_path / "studies"
    write_parquet(cl.jobs, root / "cl" / "jobs.parquet")
    write_parquet(cl.metrics, root / "cl" / "metrics.parquet")
    meta = {c: None for c in STUDY_COLUMNS} | {"study": "cl", "factorial": ["a", "b", "ab"]}
    write_parquet(pd.DataFrame([meta], columns=list(STUDY_COLUMNS)).astype(object),
                  root / "cl" / "study.parquet")
    loaded = load_study(root, "cl")
    assert list(np.asarray(loaded.meta["factorial"])) == ["a", "b", "ab"]
    assert ablation.factorial_levels(loaded) == ("a", "b", "ab")
