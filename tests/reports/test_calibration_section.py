"""The physical analog's calibration subsection (reports/calibration.py) on hand-made tables:
the nominal band check, the reference's gain with its verdict, the run conditions' range,
and the trust table with the computed reason for a scenario the method loses."""

from __future__ import annotations

import pandas as pd
import pytest

from reports import calibration
from reports.tables import Display, Study

pytestmark = pytest.mark.unit

# planar DTW and planar RMSE (m) per (scenario, model): KNODE wins on the training circle
# and loses on the large one; the reference halves nominal's error on both
ERR = {("training_circle", "cf_nominal"): 0.02, ("training_circle", "cf_knode"): 0.015,
       ("training_circle", "cf_knode_ref"): 0.008, ("large_circle", "cf_nominal"): 0.02,
       ("large_circle", "cf_knode"): 0.03, ("large_circle", "cf_knode_ref"): 0.009}
TRUST = {"training_circle": (0.5, 0.4, 0.05), "large_circle": (1.5, 2.5, 0.8)}


def _study() -> Study:
    jobs, rows, order = [], [], 0
    for (scen, model), err in ERR.items():
        for seed in range(6):
            job = f"model={model},scenario={scen},seed={seed}"
            jobs.append({"job": job, "status": "ok", "model": model, "scenario": scen,
                         "radius": 0.5 if scen == "training_circle" else 1.25, "speed": 0.5,
                         "seed": seed, "order": order, "model_seed": -1 if model ==
                         "cf_nominal" else seed % 3})
            order += 1
            scale = 1 + 0.01 * seed
            values = {"dtw_planar": 30 * err * scale, "rmse_planar": err * scale,
                      "dtw_3d": 40 * err * scale, "rmse": 2 * err * scale, "diverged": 0.0,
                      "lab_thrust0": 0.92 + 0.01 * seed}
            if model == "cf_knode":
                ratio, dist, share = TRUST[scen]
                values |= {"residual_rmse": ratio, "nominal_residual_rmse": 1.0,
                           "coverage_distance": dist, "uncovered_share": share}
            rows += [{"job": job, "task": "cascade", "model": model, "job_model": model,
                      "scenario": scen, "radius": jobs[-1]["radius"], "speed": 0.5, "seed": seed,
                      "metric": k, "value": v} for k, v in values.items()]
    meta = {"section": "physical_analog", "baseline": "cf_nominal", "primary": "cf_knode",
            "rival": "cf_knode_ref", "training": "training_circle", "reference": "cf_knode_ref"}
    return Study("physical_analog", pd.DataFrame(jobs), pd.DataFrame(rows), None, meta)


def test_calibration_band_reference_gain_conditions_and_trust():
    text = "\n".join(calibration.section(_study(), Display({}, {}, {})))
    lines = text.splitlines()
    train = next(line for line in lines if line.startswith("| 0.5 m circle"))
    assert "| 2.0" in train and "| yes |" in train  # nominal 2 cm: in the 1-3 cm band
    assert "60.0 [" in train  # reference: 1 - 0.008 / 0.02 in planar DTW
    assert "meets the >= 50 % target in planar DTW, planar RMSE, 3-D DTW" in text
    assert "`lab_thrust0` 0.92-0.97" in text
    assert "| 0.50, 0.40, 5 % |" in text  # KNODE's trust cells on the training circle
    assert ("loses to cf_nominal on the 1.25 m circle at 0.5 m/s: there the states it flew "
            "lie 2.50 training standard deviations") in text
    assert "on the training circle 0.40, 5 %" in text and "1.50x the nominal" in text
    assert "loses to cf_nominal on the 0.5 m" not in text


def _candidates(errors: dict) -> Study:
    """A physical_reference study: candidates on the training circle only, same run seeds."""
    jobs, rows = [], []
    for k, (model, err) in enumerate(errors.items()):
        for seed in range(6):
            job = f"model={model},scenario=training_circle,seed={seed}"
            jobs.append({"job": job, "status": "ok", "model": model, "scenario":
                         "training_circle", "radius": 0.5, "speed": 0.5, "seed": seed,
                         "order": 6 * k + seed, "model_seed": seed % 3})
            scale = 1 + 0.01 * seed
            rows += [{"job": job, "task": "cascade", "model": model, "job_model": model,
                      "scenario": "training_circle", "radius": 0.5, "speed": 0.5, "seed": seed,
                      "metric": m, "value": v} for m, v in
                     {"dtw_planar": 30 * err * scale, "rmse_planar": err * scale,
                      "dtw_3d": 40 * err * scale, "diverged": 0.0}.items()]
    meta = {"section": "physical_reference", "baseline": "cf_nominal",
            "training": "training_circle", "reference": "cf_knode_ref"}
    return Study("physical_reference", pd.DataFrame(jobs), pd.DataFrame(rows), None, meta)


def _trained(losses: dict) -> Study:
    rows = [{"job": f"model={m},seed={s}", "task": "train", "job_model": m, "seed": s,
             "metric": "best_val_loss", "value": v} for m, v in losses.items() for s in range(3)]
    jobs = pd.DataFrame([{"job": r["job"], "status": "ok", "model": r["job_model"],
                          "seed": r["seed"]} for r in rows])
    return Study("physical_models", jobs, pd.DataFrame(rows), None, {"section": "training"})


def test_reference_candidates_paired_with_the_analog_baseline_and_the_best_computed():
    # cf_knode_ref_state fits the clean log better but gains less: 1 - 0.012 / 0.02 = 40 %
    trained = [_trained({"cf_knode_ref": 0.01, "cf_knode_ref_state": 0.005})]
    text = "\n".join(calibration.section(_study(), Display({}, {}, {}), trained,
                                         _candidates({"cf_knode_ref_state": 0.012})))
    ref = next(line for line in text.splitlines() if line.startswith("| cf_knode_ref |"))
    cand = next(line for line in text.splitlines() if line.startswith("| cf_knode_ref_state |"))
    assert ref.startswith("| cf_knode_ref | 60.0 [") and ref.endswith("| 0.01 |")
    assert cand.startswith("| cf_knode_ref_state | 40.0 [") and cand.endswith("| 0.005 |")
    assert "The reference (cf_knode_ref) gains most in planar DTW of these 2." in text
    assert "The lowest validation loss (cf_knode_ref_state) is not the largest gain" in text
    # a candidate that gains more is named as the better reference
    better = "\n".join(calibration.section(_study(), Display({}, {}, {}), trained,
                                           _candidates({"cf_knode_ref_state": 0.004})))
    assert "cf_knode_ref_state gains more in planar DTW than the reference (80.0 against " \
           "60.0 %): it would be the better reference." in better
    # without the candidates' study the section is as before
    assert "other clean-data members" not in "\n".join(
        calibration.section(_study(), Display({}, {}, {}), trained, None))
