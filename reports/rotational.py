"""The rotational-uncertainty section: which models help when the true vehicle's
rotational dynamics differ from the nominal model's.

Per mismatch level (the job's ``rotational=`` override) and model: the closed-loop RMSE over
nominal MPC's in the same cell, and the model's derivative error along the flown states
(``vel_dot_rmse``, ``omega_dot_rmse``: the open-loop error of one step) over the nominal
model's, medians over cells and seeds; the improvement over nominal with its 95 % bootstrap
interval (reports.stats, cells = trajectory x speed).
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np
import pandas as pd

from reports import stats
from reports.tables import Display, Study, metrics_wide, override_value
from reports.text import fmt

SECTION = "rotational_uncertainty"
NAMES = ("rmse", "vel_dot_rmse", "omega_dot_rmse")
RATIOS = {"rmse": "closed-loop RMSE", "omega_dot_rmse": "omega-dot error",
          "vel_dot_rmse": "v-dot error"}


def ratio_table(study: Study, baseline: str) -> pd.DataFrame:
    """One row per run of a learned model: level, traj, speed, seed and each metric over
    the baseline's in the same level and cell."""
    wide = metrics_wide(study.metrics, NAMES)
    if wide.empty:
        return pd.DataFrame(columns=["level", "model", "traj", "speed", "seed", *NAMES])
    wide = wide.copy()
    wide["level"] = [override_value(j, "rotational") for j in wide["job"]]
    base = (wide[wide["model"] == baseline].groupby(["level", "traj", "speed"])[list(NAMES)]
            .median())
    base = base.rename(columns={name: f"{name}_base" for name in NAMES})
    runs = wide[wide["model"] != baseline].join(base, on=["level", "traj", "speed"])
    for name in NAMES:
        runs[name] = runs[name] / runs[f"{name}_base"]
    return runs[["level", "model", "traj", "speed", "seed", *NAMES]].reset_index(drop=True)


def _samples(df: pd.DataFrame, metric: str) -> list[np.ndarray]:
    return [g[metric].to_numpy(float) for _, g in df.groupby(["traj", "speed"])]


def summary(ratios: pd.DataFrame, levels: list[str], models: list[str]) -> pd.DataFrame:
    """Per level and model: each ratio's median and the closed-loop improvement over nominal
    (% [interval], P(better than nominal))."""
    rows = []
    for level in levels:
        for model in models:
            sel = ratios[(ratios["level"] == level) & (ratios["model"] == model)]
            if sel.empty:
                continue
            est = stats.improvement(_samples(sel, "rmse"))
            rows.append({"level": level, "model": model,
                         **{name: float(sel[name].median()) for name in NAMES},
                         "gain": est.value, "lo": est.lo, "hi": est.hi, "p": est.p_better})
    return pd.DataFrame(rows)


def section(study: Study, fig_dir, show: Display,
            plot: Optional[Callable] = None) -> list[str]:
    """The section's markdown (and its heat map through ``plot``: figures.level_heatmap)."""
    if not study.ran:
        return []
    baseline = str(study.meta.get("baseline") or "nominal")
    ratios = ratio_table(study, baseline)
    if ratios.empty:
        return []
    levels = list(dict.fromkeys(override_value(j, "rotational")
                                for j in study.jobs.sort_values("order")["job"]))
    models = [m for m in study.models() if m != baseline]
    table = summary(ratios, levels, models)
    seeds = sorted(int(s) for s in ratios["seed"].unique())
    lines = ["", f"## {study.meta.get('title') or 'Rotational uncertainty'}", "",
             "Each level changes the true vehicle's rotational dynamics (conf/rotational/), "
             "and every model is trained on that level's plant. Closed-loop RMSE over nominal "
             "MPC's in the same cell, and the model's derivative error along the flown "
             "states over the nominal model's (the open-loop error of one step: v-dot in "
             "m/s^2, omega-dot in rad/s^2), medians over "
             f"{', '.join(sorted(ratios['traj'].unique()))} x "
             f"{', '.join(f'{v:g}' for v in sorted(ratios['speed'].unique()))} m/s and seeds "
             f"{', '.join(map(str, seeds))}; the improvement over nominal MPC with its 95 % "
             "bootstrap interval over cells and seeds, and P(better than nominal).", "",
             "| level | model | RMSE / nominal's | improvement [%] | P | omega-dot error / "
             "nominal's | v-dot error / nominal's |", "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.level} | {show.mpc_label(r.model)} | {fmt(r.rmse, 3)} | "
                     f"{fmt(r.gain)} [{fmt(r.lo)}, {fmt(r.hi)}] | {fmt(r.p, 2)} | "
                     f"{fmt(r.omega_dot_rmse, 3)} | {fmt(r.vel_dot_rmse, 3)} |")
    helps = table[table["lo"] > 0]
    where = {m: list(helps.loc[helps["model"] == m, "level"]) for m in models}
    lines += ["", "Helps (interval above 0) at: " + ("; ".join(
        f"{show.mpc_label(m)}: {', '.join(lv)}" for m, lv in where.items() if lv)
        or "no level") + "."]
    if plot is not None and len(table):
        path = fig_dir / "rotational_uncertainty.png"
        plot(table, levels, models, {k: v for k, v in RATIOS.items()}, path,
             {m: show.mpc_label(m) for m in models})
        lines += ["", "![rotational uncertainty](figures/rotational_uncertainty.png)"]
    return lines + [""]
