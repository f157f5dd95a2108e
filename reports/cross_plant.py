"""The cross-plant section: models trained on our simulated plant flown on RotorPy's
Crazyflie (plant=rotorpy), against the same recipe trained on RotorPy (the motor-lag
studies: reports/motors.py).

Reads the ``cross_plant`` study's metrics (``rmse``, ``vel_dot_rmse``, ``diverged``).
Intervals: reports.stats over cells (trajectory x speed) and seeds.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports import stats
from reports.tables import Display, Study, metrics_wide
from reports.text import fmt

SECTION = "cross_plant"
NAMES = ("rmse", "vel_dot_rmse", "diverged")


def ratio_table(study: Study, baseline: str) -> pd.DataFrame:
    """One row per learned-model run: traj, speed, seed, model and rmse, vel_dot_rmse over
    the baseline's median in the same cell."""
    wide = metrics_wide(study.metrics, NAMES)
    if wide.empty:
        return pd.DataFrame(columns=["model", "traj", "speed", "seed", "rmse", "vel_dot_rmse"])
    base = (wide[wide["model"] == baseline].groupby(["traj", "speed"])[["rmse", "vel_dot_rmse"]]
            .median().rename(columns=lambda c: f"{c}_base"))
    runs = wide[wide["model"] != baseline].join(base, on=["traj", "speed"])
    for name in ("rmse", "vel_dot_rmse"):
        runs[name] = runs[name] / runs[f"{name}_base"]
    return runs[["model", "traj", "speed", "seed", "rmse", "vel_dot_rmse"]].reset_index(drop=True)


def _samples(df: pd.DataFrame, model: str, metric: str) -> list[np.ndarray]:
    sel = df[df["model"] == model]
    return [g[metric].to_numpy(float) for _, g in sel.groupby(["traj", "speed"])]


def transfer(ratios: pd.DataFrame, primary: str, rival: str) -> dict:
    """Each model's improvement over nominal (% [interval], P) and the share of the rival's
    (trained on the plant) improvement that the primary (trained elsewhere) keeps."""
    out = {}
    for model in (primary, rival):
        est = stats.improvement(_samples(ratios, model, "rmse"))
        sel = ratios[ratios["model"] == model]
        out[model] = {"gain": est.value, "lo": est.lo, "hi": est.hi, "p": est.p_better,
                      "rmse": float(sel["rmse"].median()) if len(sel) else float("nan"),
                      "vdot": float(sel["vel_dot_rmse"].median()) if len(sel) else float("nan")}
    head = stats.improvement(_samples(ratios, primary, "rmse"), _samples(ratios, rival, "rmse"))
    rival_gain = out[rival]["gain"]
    out["kept"] = (100.0 * out[primary]["gain"] / rival_gain
                   if np.isfinite(rival_gain) and rival_gain > 0 else float("nan"))
    out["head"] = {"gain": head.value, "lo": head.lo, "hi": head.hi, "p": head.p_better}
    return out


def section(study: Study, show: Display) -> list[str]:
    """The section's markdown."""
    lines = []
    if study.ran:
        baseline = str(study.meta.get("baseline") or "nominal")
        primary = str(study.meta.get("primary") or "knode_sim")
        rival = str(study.meta.get("rival") or "knode")
        ratios = ratio_table(study, baseline)
        wide = metrics_wide(study.metrics, NAMES)
        if len(ratios):
            res = transfer(ratios, primary, rival)
            seeds = sorted(int(s) for s in ratios["seed"].unique())
            cells = ratios.groupby(["traj", "speed"]).ngroups
            lines += ["", f"## {study.meta.get('title') or 'Cross-plant transfer'}", "",
                      "The MPC flown directly on RotorPy's Crazyflie (plant=rotorpy: "
                      "RotorPy's allocation, first-order motors and aerodynamics; "
                      f"conf/experiment/{study.name}.yaml gives its motor time constant and "
                      "whether the MPC's model has motor states). "
                      f"{show.mpc_label(primary)} is trained on our simulated plant, "
                      f"{show.mpc_label(rival)} on RotorPy. Closed-loop RMSE over nominal "
                      f"MPC's on RotorPy in the same cell, median over {cells} cells "
                      f"({', '.join(sorted(ratios['traj'].unique()))} x "
                      f"{', '.join(fmt(s, 1) for s in sorted(ratios['speed'].unique()))} m/s) "
                      f"and seeds {', '.join(map(str, seeds))}; the improvement over nominal "
                      "with its 95 % bootstrap interval over cells and seeds; v-dot error: "
                      "the model's velocity-derivative error along the flown states (RotorPy's "
                      "derivative with the motors settled) over the nominal model's.", "",
                      "| MPC | trained on | RMSE / nominal's | improvement [%] | P | "
                      "v-dot error / nominal's |", "|---|---|---|---|---|---|"]
            for model, where in ((primary, "sim_drag (ours)"), (rival, "RotorPy")):
                r = res[model]
                lines.append(f"| {show.mpc_label(model)} | {where} | {fmt(r['rmse'], 3)} | "
                             f"{fmt(r['gain'])} [{fmt(r['lo'])}, {fmt(r['hi'])}] | "
                             f"{fmt(r['p'], 2)} | {fmt(r['vdot'], 3)} |")
            h = res["head"]
            lines += ["", "Share of the improvement over nominal that survives the transfer "
                      f"({show.mpc_label(primary)}'s improvement as a share of "
                      f"{show.mpc_label(rival)}'s): {fmt(res['kept'])} %. "
                      f"{show.mpc_label(primary)}'s RMSE is {fmt(1 - h['gain'] / 100, 1)}x "
                      f"{show.mpc_label(rival)}'s [{fmt(1 - h['hi'] / 100, 1)}, "
                      f"{fmt(1 - h['lo'] / 100, 1)}], P(lower) = {fmt(h['p'], 2)}. "
                      f"Diverged flights: {int((wide['diverged'] > 0.5).sum())} of "
                      f"{len(wide)}."]
    return lines + ([""] if lines else [])
