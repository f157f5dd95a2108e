"""Report subsection of the physical analog: its calibration (is there something to learn?).

Computed from the study's tables: the baseline's time-aligned planar RMSE
per scenario against the band a real Crazyflie under motion capture reaches, the clean-data
reference model's gain over the baseline with paired intervals, the spread of the run
conditions each run drew, and each learned model's command gain from its training job;
with the reference candidates (section ``physical_reference``: other clean-data members of
the class, flown on the training circle with the same run seeds) beside the reference.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd

from reports.physical import (Roles, _pct, _values, paired, roles, runs, scenarios,
                              training_metrics)
from reports.tables import Display, Study

CALIBRATION_CM = (1.0, 3.0)  # cm: nominal's planar RMSE on the training circle
REFERENCE_GAIN = 50.0  # %: what the clean-data reference must gain over nominal
SECTION = "physical_reference"  # the reference candidates' study
GAIN_METRICS = (("dtw_planar", "planar DTW"), ("rmse_planar", "planar RMSE"),
                ("dtw_3d", "3-D DTW"))


def section(study: Study, show: Display, trained: Sequence[Study] = (),
            candidates: Study | None = None) -> list[str]:
    """The calibration lines for the physical study ([] when it has not run)."""
    if not study.ran:
        return []
    who = roles(study)
    table = runs(study)
    scen = scenarios(study, who.training)
    models = study.models() + (candidates.models() if candidates is not None else [])
    return (calibration(study, table, who, scen, show)
            + (reference_candidates(study, table, candidates, who, show, trained)
               if candidates is not None else [])
            + command_gains(trained, models, show)
            + trust(study, table, who, scen, show) + [""])


def calibration(study: Study, table: pd.DataFrame, who: Roles, scen: dict,
                show: Display) -> list[str]:
    """Is there something to learn (the calibration targets, computed): the baseline's
    planar RMSE per scenario against CALIBRATION_CM, and the clean-data reference model's
    (study meta ``reference``) gain over the baseline, with paired intervals; with the
    spread of the run conditions drawn per run (lab_* metrics)."""
    ref = str(study.meta.get("reference", ""))
    if not len(table) or who.baseline not in set(table["model"]):
        return []
    lo, hi = CALIBRATION_CM
    out = ["", "### Calibration: is there something to learn?", "",
           f"Targets: {show.mpc_label(who.baseline)}'s time-aligned planar RMS error (on the "
           f"training circle: {lo:g}-{hi:g} cm, as a real Crazyflie under motion capture) and "
           + (f"the clean-data reference ({show.mpc_label(ref)}: {show.label(ref)}; target: "
              f">= {REFERENCE_GAIN:g} % better than {show.mpc_label(who.baseline)}), improvement "
              "[%] from the median paired ratio [95 % CI]:" if ref in set(table["model"])
              else "no reference model in this study:"), "",
           f"| scenario | {show.label(who.baseline)} planar RMSE [cm], median [25th, 75th] | "
           "in target | reference gain, planar DTW | planar RMSE | 3-D DTW |",
           "|---|---|---|---|---|---|"]
    verdicts = {}
    for name, label in scen.items():
        v = 100 * _values(table, who.baseline, (name,), "rmse_planar")
        v = v[np.isfinite(v)]
        if not len(v):
            continue
        med = float(np.median(v))
        band = "yes" if lo <= med <= hi else "no"
        gains = ([paired(table, name, ref, who.baseline, m) for m in
                  ("dtw_planar", "rmse_planar", "dtw_3d")] if ref in set(table["model"])
                 else [])
        if gains:
            verdicts[name] = [g.improvement[0] >= REFERENCE_GAIN for g in gains]
        out.append(f"| {label} | {med:.2f} [{np.percentile(v, 25):.2f}, "
                   f"{np.percentile(v, 75):.2f}] | {band} | "
                   + (" | ".join(_pct(g) for g in gains) if gains else "n/a | n/a | n/a") + " |")
    if who.training in verdicts:
        met = [m for m, ok in zip(("planar DTW", "planar RMSE", "3-D DTW"),
                                  verdicts[who.training]) if ok]
        out += ["", f"On the training circle the reference meets the >= {REFERENCE_GAIN:g} % "
                "target in " + (", ".join(met) if met else "no metric") + "."]
    out += _conditions(study)
    return out


def reference_candidates(study: Study, table: pd.DataFrame, candidates: Study, who: Roles,
                         show: Display, trained: Sequence[Study] = ()) -> list[str]:
    """The reference beside the candidates' study's models on the training circle: each one's
    gain over the baseline (paired by run seed with the physical study's baseline runs) and
    its validation loss, and which one gains most in planar DTW (computed)."""
    ref = str(study.meta.get("reference", ""))
    if not candidates.ran or ref not in set(table["model"]):
        return []
    both = pd.concat([table, runs(candidates)], ignore_index=True)
    names = [ref, *[m for m in candidates.models() if m != ref]]
    losses = training_metrics(trained, names)
    val = (losses[losses["metric"] == "best_val_loss"].groupby("job_model")["value"].median()
           if not losses.empty else pd.Series(dtype=float))
    gains = {m: [paired(both, who.training, m, who.baseline, metric)
                 for metric, _ in GAIN_METRICS] for m in names}
    out = ["", f"The reference beside the other clean-data members of its class that "
           f"{candidates.name} flies on the training circle with the same run seeds "
           f"(improvement over {show.mpc_label(who.baseline)} [%], median paired ratio [95 % CI]; "
           "validation loss: the one-step loss on the held-out clean log, median over training "
           "seeds):", "",
           "| model | " + " | ".join(label for _, label in GAIN_METRICS) + " | validation loss |",
           "|---" * (2 + len(GAIN_METRICS)) + "|"]
    for m in names:
        loss = f"{val[m]:.4g}" if m in val else "n/a"
        out.append(f"| {show.label(m)} | " + " | ".join(_pct(g) for g in gains[m])
                   + f" | {loss} |")
    scored = {m: g[0].improvement[0] for m, g in gains.items() if np.isfinite(g[0].value)}
    if scored:
        best = max(scored, key=scored.get)
        out += ["", (f"The reference ({show.label(ref)}) gains most in planar DTW of these "
                     f"{len(scored)}." if best == ref else
                     f"{show.label(best)} gains more in planar DTW than the reference "
                     f"({scored[best]:.1f} against {scored[ref]:.1f} %): it would be the "
                     "better reference.")
                + (f" The lowest validation loss ({show.label(val.idxmin())}) is not the "
                   "largest gain: the better fit to the clean log is not the better MPC."
                   if len(val) and val.idxmin() != best else "")]
    return out


def _conditions(study: Study) -> list[str]:
    """The run conditions drawn per run (lab_* metrics of the runs): their range."""
    m = study.metrics
    if m.empty or "metric" not in m:
        return []
    lab = m[m["metric"].astype(str).str.startswith("lab_")]
    if lab.empty:
        return []
    parts = []
    for metric, g in lab.groupby("metric"):
        v = g["value"].to_numpy(float)
        parts.append(f"`{metric}` {np.min(v):.3g}-{np.max(v):.3g}")
    return ["", "Run conditions drawn from each run's seed, range over the runs: "
            + ", ".join(parts) + "."]


def command_gains(trained: Sequence[Study], frameworks: Sequence[str],
                  show: Display) -> list[str]:
    """Each learned framework's command gain (train task's command_gain_*: d vdot / d a as
    the model believes it, 1 = the double integrator), median over training seeds."""
    m = training_metrics(trained, frameworks)
    if m.empty:
        return []
    gains = m[m["metric"].astype(str).str.startswith("command_gain_")]
    if gains.empty:
        return []
    med = gains.groupby(["job_model", "metric"])["value"].median().unstack()
    rows = [f"| {show.mpc_label(f)} | " + " | ".join(
        f"{med.loc[f, c]:.2f}" if c in med else "n/a"
        for c in ("command_gain_x", "command_gain_y", "command_gain_z")) + " |"
        for f in frameworks if f in med.index]
    return ["", "Command gain of each learned model: d(vdot)/d(a_cmd) per axis as the model "
            "believes it, median over its training samples and seeds (1: the nominal double "
            "integrator). Below 1 the MPC sends larger commands than the nominal one would "
            "for the same plan; a residual that reads the command learns this from closed-loop "
            "logs, where the command and the state move together.", "",
            "| model | x | y | z |", "|---|---|---|---|"] + rows

TRUST = ("residual_rmse", "nominal_residual_rmse", "coverage_distance", "uncovered_share")


def trust(study: Study, table: pd.DataFrame, who: Roles, scen: dict,
          show: Display) -> list[str]:
    """Where each learned model may be trusted (its runs' residual_fit metrics, median over
    runs): its velocity-derivative error over the nominal model's on the states it flew,
    and how far those states lie from its training data; then, for each scenario where the
    method loses to the baseline, the computed reason in those terms."""
    m = study.metrics
    if m.empty or "metric" not in m or not m["metric"].isin(TRUST).any():
        return []
    sel = m[m["metric"].isin(TRUST)]
    med = sel.groupby(["scenario", "job_model", "metric"])["value"].median().unstack()
    models = [f for f in study.models() if f in set(med.index.get_level_values(1))]
    out = ["", "Where each learned model may be trusted, on the states it flew (median over "
           "runs): its error in the velocity derivative over the nominal model's on the same "
           "samples (below 1: it predicts the flight better than the nominal model), and the "
           "distance of those samples (in its inputs) to the nearest training sample, in "
           "training standard deviations, with the share farther than 1:", "",
           "| scenario | " + " | ".join(f"{show.label(f)}: error ratio, distance, uncovered"
                                        for f in models) + " |",
           "|---" * (1 + len(models)) + "|"]
    cell = {}
    for name, label in scen.items():
        row = []
        for f in models:
            if (name, f) not in med.index:
                row.append("n/a")
                continue
            r = med.loc[(name, f)]
            cell[(name, f)] = (r["residual_rmse"] / r["nominal_residual_rmse"],
                               r["coverage_distance"], r["uncovered_share"])
            ratio, dist, share = cell[(name, f)]
            row.append(f"{ratio:.2f}, {dist:.2f}, {100 * share:.0f} %")
        out.append(f"| {label} | " + " | ".join(row) + " |")
    losses = [s for s in scen if paired(table, s, who.method, who.baseline).value > 1]
    base = cell.get((who.training, who.method))
    for name in losses:
        here = cell.get((name, who.method))
        if here is None:
            continue
        out += ["", f"{show.mpc_label(who.method)} loses to {show.mpc_label(who.baseline)} on "
                f"the {scen[name]}: there the states it flew lie {here[1]:.2f} training "
                f"standard deviations from its training data ({100 * here[2]:.0f} % farther "
                "than 1"
                + (f"; on the training circle {base[1]:.2f}, {100 * base[2]:.0f} %"
                   if base is not None and name != who.training else "")
                + f"), and its velocity-derivative error there is {here[0]:.2f}x the nominal "
                "model's."]
    return out
