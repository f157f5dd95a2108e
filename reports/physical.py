"""Report section for the physical-experiment analog (paper Sec. IV-C, Figs. 6-7).

Reads the ``physical_analog`` study's tables only: one planar DTW per run (scenario x
framework x noise seed). Improvements are 100 (1 - median A / median B) % over runs, as
the paper computes them; the generalisation figure is the combined median over the three
generalisation scenarios' runs. KNODE-MPC against nominal MPC is also given per scenario
as the median [25th, 75th percentile] of the per-seed ratio (same noise seed, paired).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from reports.tables import Study

STUDY = "physical_analog"
SCENARIOS = {"training_circle": "0.5 m circle at 0.5 m/s (training)",
             "small_circle": "0.3 m circle at 0.5 m/s", "large_circle": "1.25 m circle at 0.5 m/s",
             "slow_circle": "0.5 m circle at 0.3 m/s"}
TRAINING = "training_circle"
GENERALISATION = ("small_circle", "large_circle", "slow_circle")
FRAMEWORKS = ("nominal", "gp", "knode")
# (key, description, paper %) from Sec. IV-C
PAPER = (("train_vs_nominal", "training circle, KNODE-MPC vs nominal MPC", 34.1),
         ("train_vs_gp", "training circle, KNODE-MPC vs GP-MPC", 12.4),
         ("gen_vs_nominal", "generalisation (combined), KNODE-MPC vs nominal MPC", 21.0),
         ("gen_vs_gp", "generalisation (combined), KNODE-MPC vs GP-MPC", 14.6))


def runs(study: Study) -> pd.DataFrame:
    """One row per finished run: scenario, model, seed, dtw_planar, ok (finite, not diverged)."""
    m = study.metrics
    cols = ["scenario", "model", "seed", "dtw_planar", "rmse", "diverged", "failed_solves", "ok"]
    if m.empty or "scenario" not in m:
        return pd.DataFrame(columns=cols)
    m = m[m["model"] == m["job_model"].str.replace("cf_", "", regex=False)] \
        if "job_model" in m else m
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


def headlines(table: pd.DataFrame) -> list[tuple[str, str, float, float]]:
    """(key, description, paper %, measured %) for the paper's four physical numbers."""
    groups = {"train": (TRAINING,), "gen": GENERALISATION}
    out = []
    for key, note, paper in PAPER:
        grp, _, other = key.partition("_vs_")
        scen = groups[grp]
        out.append((key, note, paper, _improvement(_values(table, "knode", scen),
                                                   _values(table, other, scen))))
    return out


def paired_ratios(table: pd.DataFrame, scenario: str, model: str = "knode",
                  base: str = "nominal") -> np.ndarray:
    """DTW of model / DTW of base for each noise seed both ran ok in the scenario."""
    sel = table[(table["scenario"] == scenario) & table["ok"]]
    a = sel[sel["model"] == model].set_index("seed")["dtw_planar"]
    b = sel[sel["model"] == base].set_index("seed")["dtw_planar"]
    common = a.index.intersection(b.index)
    return (a[common] / b[common]).to_numpy(float)


def figure_label(model: str) -> str:
    return {"nominal": "nominal MPC", "gp": "GP-MPC", "knode": "KNODE-MPC"}[model]


def _f(v: float, digits: int = 1) -> str:
    return "n/a" if not np.isfinite(v) else f"{v:.{digits}f}"


def section(study: Study, fig_dir: Path, bars) -> list[str]:
    """Markdown of the section (figures drawn by ``bars(stats, table, scenarios, title, path)``)."""
    lines = ["## Physical-experiment analog (Sec. IV-C, Figs. 6-7)", ""]
    if not study.ran:
        return lines + ["Not run (`python -m tasks.cascade -m +experiment=physical_analog`).", ""]
    table = runs(study)
    st = stats(table)
    seeds = int(table.groupby(["scenario", "model"]).size().max()) if len(table) else 0
    gen = sorted(set(table["scenario"]) & set(GENERALISATION), key=GENERALISATION.index)
    lines += ["RotorPy's Crazyflie (aerodynamics on, 32 g with markers) flown by an MPC that "
              "sends 3-D acceleration commands at the mocap rate (98 Hz) to RotorPy's SE(3) "
              "geometric controller running at 490 Hz; poses from an emulated Vicon (noise, "
              "one frame of latency), velocity estimated from positions; models trained on "
              "logs of the 0.5 m and 1 m circles at 0.5 m/s, velocities Butterworth-filtered "
              "(README, 'Physical-experiment analog'). Planar DTW of the true path against "
              f"the reference; up to {seeds} noise seed(s) per framework and scenario; "
              f"generalisation = the {len(gen)} scenario(s) {', '.join(gen) or 'none'} combined.",
              "", "| paper number | paper [%] | measured [%] |", "|---|---|---|"]
    for _, note, paper, measured in headlines(table):
        lines.append(f"| {note} | {paper:.1f} | {_f(measured)} |")
    lines += ["", "KNODE-MPC against nominal MPC in each scenario (planar DTW, median "
              "[25th, 75th percentile] over runs; ratio: per noise seed, paired):", "",
              "| scenario | nominal MPC | GP-MPC | KNODE-MPC | KNODE / nominal | "
              "improvement of medians [%] | runs ok (n/g/k) |", "|---|---|---|---|---|---|---|"]
    for scen, label in SCENARIOS.items():
        row = {m: st[(st["scenario"] == scen) & (st["model"] == m)] for m in FRAMEWORKS}
        if all(r.empty for r in row.values()):
            lines.append(f"| {label} | not run | | | | | |")
            continue
        cell = {m: (f"{r['median'].iloc[0]:.4f} [{r['q25'].iloc[0]:.4f}, {r['q75'].iloc[0]:.4f}]"
                    if len(r) and r['n'].iloc[0] else "no run") for m, r in row.items()}
        ratio = paired_ratios(table, scen)
        rtxt = (f"{np.median(ratio):.3f} [{np.percentile(ratio, 25):.3f}, "
                f"{np.percentile(ratio, 75):.3f}]" if len(ratio) else "n/a")
        imp = _improvement(_values(table, "knode", (scen,)), _values(table, "nominal", (scen,)))
        counts = "/".join(str(int(r["n"].iloc[0])) if len(r) else "0" for r in row.values())
        lines.append(f"| {label} | {cell['nominal']} | {cell['gp']} | {cell['knode']} | {rtxt} "
                     f"| {_f(imp)} | {counts} |")
    lines += ["", "Secondary (not a paper metric): 3-D position RMSE [m], median over runs. The "
              "vertical error is mostly the markers' 2 g that the on-board controller does "
              "not know about; the planar DTW above does not see it.", "",
              "| scenario | " + " | ".join(figure_label(m) for m in FRAMEWORKS) + " |",
              "|---" * (1 + len(FRAMEWORKS)) + "|"]
    for scen, label in SCENARIOS.items():
        vals = [table[(table["scenario"] == scen) & (table["model"] == m) & table["ok"]]["rmse"]
                for m in FRAMEWORKS]
        if any(len(v) for v in vals):
            lines.append(f"| {label} | " + " | ".join(
                f"{np.median(v):.4f}" if len(v) else "no run" for v in vals) + " |")
    bars(st, table, (TRAINING,), "Training circle (Fig. 6)", fig_dir / "fig6_physical_training.png")
    bars(st, table, GENERALISATION, "Generalisation (Fig. 7)",
         fig_dir / "fig7_physical_generalisation.png")
    lines += ["", "![Fig. 6](figures/fig6_physical_training.png)", "",
              "![Fig. 7](figures/fig7_physical_generalisation.png)", ""]
    return lines
