"""Report section for the physical-experiment analog (paper Sec. IV-C, Figs. 6-7).

Reads the study's tables only: one planar DTW per run (scenario x framework x noise seed).
The frameworks are the study's job models; which one is the method, the baseline and the
rival, and which scenario it was trained on, come from the study's metadata
(``primary``, ``baseline``, ``rival``, ``training``); labels and colours from the models'
display blocks. Improvements are 100 (1 - median A / median B) % over runs, as the paper
computes them; the generalisation figure is the combined median over the other scenarios'
runs. The method against the baseline is also given per scenario as the median [25th, 75th
percentile] of the per-seed ratio (same noise seed, paired).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from reports.tables import Display, Study

SECTION = "physical_analog"
# (key, description with {method}/{baseline}/{rival} labels, paper %) from Sec. IV-C
PAPER = (("train_vs_nominal", "training circle, {method} vs {baseline}", 34.1),
         ("train_vs_gp", "training circle, {method} vs {rival}", 12.4),
         ("gen_vs_nominal", "generalisation (combined), {method} vs {baseline}", 21.0),
         ("gen_vs_gp", "generalisation (combined), {method} vs {rival}", 14.6))


@dataclass(frozen=True)
class Roles:
    """Which framework (job model) is the method, the baseline and the rival, and the
    scenario the models were trained on (from the study's metadata)."""

    method: str
    baseline: str
    rival: str
    training: str


def roles(study: Study) -> Roles:
    meta = study.meta
    return Roles(str(meta.get("primary", "")), str(meta.get("baseline", "")),
                 str(meta.get("rival", "")), str(meta.get("training", "")))


def scenarios(study: Study, training: str) -> dict[str, str]:
    """Scenario -> title ('<r> m circle at <v> m/s'), in the sweep's order."""
    jobs = study.jobs.sort_values("order") if "order" in study.jobs else study.jobs
    out = {}
    for scen in dict.fromkeys(jobs["scenario"].dropna()):
        sel = study.metrics[study.metrics["scenario"] == scen] if len(study.metrics) else jobs
        sel = sel if len(sel) else jobs[jobs["scenario"] == scen]
        r, v = float(sel["radius"].median()), float(sel["speed"].median())
        name = f"{r:g} m circle at {v:g} m/s" if np.isfinite(r) else str(scen)
        out[str(scen)] = name + (" (training)" if scen == training else "")
    return out


def runs(study: Study) -> pd.DataFrame:
    """One row per finished run: scenario, model (the job's model), seed, dtw_planar, ok
    (finite, not diverged)."""
    m = study.metrics
    cols = ["scenario", "model", "seed", "dtw_planar", "rmse", "diverged", "failed_solves", "ok"]
    if m.empty or "scenario" not in m:
        return pd.DataFrame(columns=cols)
    m = m[m["task"] == "cascade"].assign(model=lambda d: d["job_model"]) \
        if "job_model" in m and "task" in m else m
    wide = m.pivot_table(index=["scenario", "model", "seed"], columns="metric", values="value",
                         aggfunc="first").reset_index()
    for c in ("diverged", "failed_solves"):
        if c not in wide:
            wide[c] = 0.0
    if "rmse" not in wide:
        wide["rmse"] = np.nan
    wide["ok"] = np.isfinite(wide["dtw_planar"]) & (wide["diverged"] == 0)
    return wide[cols]


def stats(table: pd.DataFrame) -> pd.DataFrame:
    """Per (scenario, model): n runs ok, n failed, median and 25th/75th percentile DTW."""
    rows = []
    for (scen, model), g in table.groupby(["scenario", "model"]):
        v = g.loc[g["ok"], "dtw_planar"].to_numpy(float)
        rows.append({"scenario": scen, "model": model, "n": len(v), "failed": int((~g["ok"]).sum()),
                     "median": np.median(v) if len(v) else np.nan,
                     "q25": np.percentile(v, 25) if len(v) else np.nan,
                     "q75": np.percentile(v, 75) if len(v) else np.nan})
    return pd.DataFrame(rows, columns=["scenario", "model", "n", "failed", "median", "q25", "q75"])


def _values(table: pd.DataFrame, model: str, scenarios) -> np.ndarray:
    sel = table[(table["model"] == model) & table["scenario"].isin(scenarios) & table["ok"]]
    return sel["dtw_planar"].to_numpy(float)


def _improvement(a: np.ndarray, b: np.ndarray) -> float:
    if not len(a) or not len(b):
        return float("nan")
    return 100.0 * (1.0 - np.median(a) / np.median(b))


def headlines(table: pd.DataFrame, who: Roles,
              show: Display = Display({}, {}, {})) -> list[tuple[str, str, float, float]]:
    """(key, description, paper %, measured %) for the paper's four physical numbers."""
    others = tuple(s for s in dict.fromkeys(table["scenario"]) if s != who.training)
    groups = {"train": (who.training,), "gen": others}
    out = []
    for key, note, paper in PAPER:
        grp, _, other = key.partition("_vs_")
        against = who.baseline if other == "nominal" else who.rival
        text = note.format(method=show.mpc_label(who.method),
                           baseline=show.mpc_label(who.baseline), rival=show.mpc_label(who.rival))
        out.append((key, text, paper, _improvement(_values(table, who.method, groups[grp]),
                                                   _values(table, against, groups[grp]))))
    return out


def paired_ratios(table: pd.DataFrame, scenario: str, model: str, base: str) -> np.ndarray:
    """DTW of model / DTW of base for each noise seed both ran ok in the scenario."""
    sel = table[(table["scenario"] == scenario) & table["ok"]]
    a = sel[sel["model"] == model].set_index("seed")["dtw_planar"]
    b = sel[sel["model"] == base].set_index("seed")["dtw_planar"]
    common = a.index.intersection(b.index)
    return (a[common] / b[common]).to_numpy(float)


def _f(v: float, digits: int = 1) -> str:
    return "n/a" if not np.isfinite(v) else f"{v:.{digits}f}"


def section(study: Study, fig_dir: Path, bars, show: Display) -> list[str]:
    """Markdown of the section (figures drawn by ``bars(stats, table, scenarios, frameworks,
    labels, colours, title, path)``)."""
    lines = [f"## {study.meta.get('title') or 'Physical-experiment analog'} (Sec. IV-C)", ""]
    if not study.ran:
        return lines + [f"Not run (`python -m tasks.cascade -m +experiment={study.name}`).", ""]
    who = roles(study)
    table = runs(study)
    st = stats(table)
    scen = scenarios(study, who.training)
    frameworks = study.models()
    labels = {m: show.mpc_label(m) for m in frameworks}
    colours = {m: show.colour(m) for m in frameworks}
    seeds = int(table.groupby(["scenario", "model"]).size().max()) if len(table) else 0
    gen = [s for s in scen if s != who.training and s in set(table["scenario"])]
    lines += ["RotorPy's Crazyflie (aerodynamics on, 32 g with markers) flown by an MPC that "
              "sends 3-D acceleration commands at the mocap rate (98 Hz) to RotorPy's SE(3) "
              "geometric controller running at 490 Hz; poses from an emulated Vicon (noise, "
              "one frame of latency), velocity estimated from positions; models trained on "
              "logs of the 0.5 m and 1 m circles at 0.5 m/s, velocities Butterworth-filtered "
              "(docs/physical_analog.md). Planar DTW of the true path against "
              f"the reference; up to {seeds} noise seed(s) per framework and scenario; "
              f"generalisation = the {len(gen)} scenario(s) {', '.join(gen) or 'none'} combined.",
              "", "| paper number | paper [%] | measured [%] |", "|---|---|---|"]
    for _, note, paper, measured in headlines(table, who, show):
        lines.append(f"| {note} | {paper:.1f} | {_f(measured)} |")
    lines += ["", f"{labels.get(who.method, who.method)} against {labels.get(who.baseline)} in "
              "each scenario (planar DTW, median [25th, 75th percentile] over runs; ratio: per "
              "noise seed, paired):", "",
              "| scenario | " + " | ".join(labels.values())
              + f" | {show.label(who.method)} / {show.label(who.baseline)} | "
              "improvement of medians [%] | runs ok (" + "/".join(
                  show.label(m)[0].lower() for m in frameworks) + ") |",
              "|---" * (len(frameworks) + 4) + "|"]
    for name, label in scen.items():
        row = {m: st[(st["scenario"] == name) & (st["model"] == m)] for m in frameworks}
        if all(r.empty for r in row.values()):
            lines.append(f"| {label} | not run |" + " |" * (len(frameworks) + 2))
            continue
        cell = {m: (f"{r['median'].iloc[0]:.4f} [{r['q25'].iloc[0]:.4f}, {r['q75'].iloc[0]:.4f}]"
                    if len(r) and r['n'].iloc[0] else "no run") for m, r in row.items()}
        ratio = paired_ratios(table, name, who.method, who.baseline)
        rtxt = (f"{np.median(ratio):.3f} [{np.percentile(ratio, 25):.3f}, "
                f"{np.percentile(ratio, 75):.3f}]" if len(ratio) else "n/a")
        imp = _improvement(_values(table, who.method, (name,)),
                           _values(table, who.baseline, (name,)))
        counts = "/".join(str(int(r["n"].iloc[0])) if len(r) else "0" for r in row.values())
        lines.append(f"| {label} | " + " | ".join(cell.values()) + f" | {rtxt} "
                     f"| {_f(imp)} | {counts} |")
    lines += ["", "Secondary (not a paper metric): 3-D position RMSE [m], median over runs. The "
              "vertical error is mostly the markers' 2 g that the on-board controller does "
              "not know about; the planar DTW above does not see it.", "",
              "| scenario | " + " | ".join(labels.values()) + " |",
              "|---" * (1 + len(frameworks)) + "|"]
    for name, label in scen.items():
        vals = [table[(table["scenario"] == name) & (table["model"] == m) & table["ok"]]["rmse"]
                for m in frameworks]
        if any(len(v) for v in vals):
            lines.append(f"| {label} | " + " | ".join(
                f"{np.median(v):.4f}" if len(v) else "no run" for v in vals) + " |")
    train = {s: t for s, t in scen.items() if s == who.training}
    bars(st, table, train, frameworks, labels, colours, "Training circle (Fig. 6)",
         fig_dir / "fig6_physical_training.png")
    bars(st, table, {s: t for s, t in scen.items() if s != who.training}, frameworks, labels,
         colours, "Generalisation (Fig. 7)", fig_dir / "fig7_physical_generalisation.png")
    lines += ["", "![Fig. 6](figures/fig6_physical_training.png)", "",
              "![Fig. 7](figures/fig7_physical_generalisation.png)", ""]
    return lines
