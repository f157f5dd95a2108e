"""The motor-lag sections: the MPC on RotorPy against the motor time constant, RotorPy's
Crazyflies as shipped, a mismatched motor model, motor-aware against 12-state KNODE-MPC,
the real vehicle's fitted lag, and the cross-plant transfer at the shipped lag.

Reads the studies' metrics (``rmse``, ``max_error``, ``diverged``) and the swept keys from
each job's name (``vehicle.motor_tau``: the plant's and the matched MPC's tau;
``mpc/motor``: none = the 12-state MPC, first_order = motor-aware; ``mpc.motor.tau_scale``;
``plant``). Intervals: reports.stats over cells (trajectory x radius x speed) and seeds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np
import pandas as pd

from reports import cross_plant, stats
from reports.tables import CELL, Display, Study, metrics_wide, override_value
from reports.text import fmt

LAG_SECTION = "cross_plant_lag"
SHIPPED_SECTION, REFERENCE_SECTION = "rotorpy_shipped", "rotorpy_shipped_reference"
MISMATCH_SECTION, KNODE_SECTION = "motor_mismatch", "motor_knode"
REAL_SECTION, CROSS_SECTION = "real_vehicle_lag", "cross_plant_shipped"
SECTIONS = (LAG_SECTION, SHIPPED_SECTION, REFERENCE_SECTION, MISMATCH_SECTION, KNODE_SECTION,
            REAL_SECTION, CROSS_SECTION)
NAMES = ("rmse", "max_error", "diverged")
MPCS = {"none": "12-state", "first_order": "motor-aware"}
KEYS = {"tau": "vehicle.motor_tau", "motor": "mpc.motor", "scale": "mpc.motor.tau_scale",
        "plant": "plant"}


def flights(study: Study) -> pd.DataFrame:
    """One row per flight: the metrics, the cell, seed, model and the swept keys (KEYS; a
    key a study does not sweep: its study-wide value, e.g. mpc/motor from meta)."""
    wide = metrics_wide(study.metrics, NAMES)
    if wide.empty:
        return wide
    for col, key in KEYS.items():
        wide[col] = [override_value(j, key) for j in wide["job"]]
    wide["tau"] = pd.to_numeric(wide["tau"], errors="coerce")
    wide["scale"] = pd.to_numeric(wide["scale"], errors="coerce").fillna(1.0)
    wide["motor"] = wide["motor"].fillna("")  # a study that does not sweep it
    wide["bad"] = wide["diverged"] > 0.5
    return wide


def _cells(df: pd.DataFrame) -> list[np.ndarray]:
    return [g["rmse"].to_numpy(float) for _, g in df.groupby(list(CELL))]


def _paired(a: pd.DataFrame, b: pd.DataFrame) -> tuple[list, list]:
    """Per-cell samples of a and b on the cells both have (same order)."""
    ka, kb = dict(iter(a.groupby(list(CELL)))), dict(iter(b.groupby(list(CELL))))
    keys = sorted(set(ka) & set(kb))
    return ([ka[k]["rmse"].to_numpy(float) for k in keys],
            [kb[k]["rmse"].to_numpy(float) for k in keys])


def _improvement(a: pd.DataFrame, b: pd.DataFrame) -> str:
    est = stats.improvement(*_paired(a, b))
    return f"{fmt(est.value)} % [{fmt(est.lo)}, {fmt(est.hi)}]"


def _med(df: pd.DataFrame, scale: float = 100.0) -> str:
    """Median RMSE (cm) over cells (medians over seeds within a cell), n/a when empty."""
    meds = [np.median(c) for c in _cells(df)]
    return fmt(scale * float(np.median(meds)), 2) if meds else "n/a"


def _div(df: pd.DataFrame) -> str:
    return f"{int(df['bad'].sum())}/{len(df)}"


def lag_section(study: Study, show: Display, fig_dir: Optional[Path] = None,
                draw: Optional[Callable] = None) -> list[str]:
    """RMSE and diverged flights per tau_m, for the 12-state and the motor-aware MPC; with
    ``draw`` (figures.lag_curves) its figure in fig_dir."""
    df = flights(study)
    if df.empty:
        return []
    figure = []
    if draw is not None and fig_dir is not None:
        draw(df, show, fig_dir / "motor_lag.png")
        figure = ["", "![RMSE against the motor time constant](figures/motor_lag.png)"]
    base = str(study.meta.get("baseline") or "nominal")
    models = sorted(dict.fromkeys(df["model"]), key=lambda m: (m != base, m))  # baseline first
    combos = [(m, mpc) for m in models for mpc in MPCS if ((df["model"] == m)
                                                           & (df["motor"] == mpc)).any()]
    head = " | ".join(f"{MPCS[mpc]} {show.mpc_label(m)}: RMSE [cm], diverged"
                      for m, mpc in combos)
    lines = [f"| tau_m [s] | {head} |", "|---|" + "---|" * len(combos)]
    for tau, g in sorted(df.groupby("tau")):
        cols = []
        for m, mpc in combos:
            sel = g[(g["model"] == m) & (g["motor"] == mpc)]
            cols.append(f"{_med(sel)}, {_div(sel)}")
        lines.append(f"| {fmt(tau, 2)} | " + " | ".join(cols) + " |")
    aware = df[df["motor"] == "first_order"]
    cells = df.groupby(list(CELL)).ngroups
    target = int(aware["bad"].sum()) == 0
    return ["", f"### {study.meta.get('title') or 'The MPC against the motor lag'}", "",
            f"RotorPy's Crazyflie with its motor time constant tau_m swept (its file: 0.072 s; "
            f"the MPC steps every 0.05 s), {cells} cells "
            f"({', '.join(sorted(df['traj'].unique()))} x "
            f"{', '.join(fmt(s, 1) for s in sorted(df['speed'].unique()))} m/s, 4 m) per "
            "tau_m. The 12-state MPC's model has no motor dynamics; the motor-aware MPC's "
            "rotor speeds are states, its tau matched to the plant's. RMSE: the median over "
            "cells, of flights to their end or, diverged, until then; diverged: flights that "
            "flipped or left the reference, of those flown.", "", *lines, "",
            f"- With matched lag, no motor-aware flight diverges at any tau_m from "
            f"{fmt(df['tau'].min(), 2)} to {fmt(df['tau'].max(), 2)} s, for any model: "
            f"{int(aware['bad'].sum())} of {len(aware)} diverged "
            f"({'met' if target else 'not met'}).", *figure]


def shipped_section(shipped: Study, reference: Study) -> list[str]:
    """The motor-aware MPC on RotorPy's Crazyflies as shipped against the 12-state MPC at
    tau_m = 0.01 s, cell by cell."""
    a = flights(shipped)
    b = flights(reference) if reference is not None else pd.DataFrame(columns=a.columns)
    if a.empty:
        return []
    lines = ["| plant | trajectory | radius [m] | speed [m/s] | motor-aware, shipped: RMSE "
             "[cm] | 12-state, tau_m 0.01 s: RMSE [cm] | ratio | diverged |",
             "|---|---|---|---|---|---|---|---|"]
    ratios, worst = [], 0.0
    for (plant, *cell), g in sorted(a.groupby(["plant", *CELL])):
        ref = b[(b["plant"] == plant) & (b["traj"] == cell[0])
                & np.isclose(b["radius"], cell[1]) & np.isclose(b["speed"], cell[2])]
        r_a = float(g["rmse"].median())
        r_b = float(ref["rmse"].median()) if len(ref) else float("nan")
        ratio = r_a / r_b if np.isfinite(r_b) else float("nan")
        ratios.append(ratio)
        worst = max(worst, ratio) if np.isfinite(ratio) else worst
        lines.append(f"| {plant} | {cell[0]} | {fmt(cell[1], 0)} | {fmt(cell[2], 1)} | "
                     f"{fmt(100 * r_a, 2)} | {fmt(100 * r_b, 2)} | {fmt(ratio, 2)} | "
                     f"{_div(g)} |")
    n_bad = int(a["bad"].sum())
    ok = n_bad == 0 and bool(ratios) and all(np.isfinite(r) and r <= 2.0 for r in ratios)
    return ["", f"## {shipped.meta.get('title') or 'RotorPy as shipped'}", "",
            "RotorPy's two Crazyflies with their motors as shipped (plant=rotorpy: "
            "Crazyflie 2.0, tau_m 0.072 s; plant=rotorpy_brushless: Crazyflie 2.1 "
            "Brushless, 0.05 s) flown by the motor-aware nominal MPC, beside the 12-state "
            "nominal MPC on the same vehicle with its motors shortened to 0.01 s (study "
            "rotorpy_shipped_reference). Nominal MPC is seed-free: one flight per cell.", "",
            *lines, "",
            f"- Target: 0 diverged flights and RMSE <= 2x the 12-state MPC's at tau_m = "
            f"0.01 s in every cell: {n_bad} diverged, the largest ratio {fmt(worst, 2)} "
            f"({'met' if ok else 'not met'})."]


def mismatch_section(study: Study, show: Display) -> list[str]:
    """RMSE with the MPC's tau at tau_scale x the plant's over the matched RMSE, per cell and
    seed, with a bootstrap interval; divergences counted."""
    df = flights(study)
    if df.empty:
        return []
    lines = ["| model | plant tau_m [s] | MPC's tau / plant's | RMSE / matched RMSE | "
             "diverged |", "|---|---|---|---|---|"]
    keys = [*CELL, "seed"]
    for (model, tau), g in df.groupby(["model", "tau"], sort=False):
        matched = g[np.isclose(g["scale"], 1.0)].set_index(keys)["rmse"]
        for scale, h in sorted(g.groupby("scale")):
            if np.isclose(scale, 1.0):
                continue
            pairs = h.set_index(keys)["rmse"].to_frame("a").join(matched.rename("b"),
                                                                 how="inner")
            groups = [(grp["a"].to_numpy(float), grp["b"].to_numpy(float))
                      for _, grp in pairs.groupby(level=list(CELL))]
            est = stats.geometric_mean_ratio(groups) if groups else stats.NO_RATIO
            lines.append(f"| {show.mpc_label(model)} | {fmt(tau, 3)} | {fmt(scale, 1)} | "
                         f"{fmt(est.value, 2)} [{fmt(est.lo, 2)}, {fmt(est.hi, 2)}] | "
                         f"{_div(h)} |")
    matched_bad = int(df[np.isclose(df["scale"], 1.0)]["bad"].sum())
    return ["", f"### {study.meta.get('title') or 'A mismatched motor model'}", "",
            "The motor-aware MPC on RotorPy with its motor time constant at 0.5x and 2x the "
            "plant's (mpc.motor.tau_scale), each flight's RMSE over the matched flight's in "
            "the same cell and seed: the geometric mean of the ratios with its 95 % "
            "bootstrap interval over cells and seeds. A diverged flight's RMSE is over the "
            "flight until it diverged.", "", *lines, "",
            f"- Matched flights diverged: {matched_bad} of "
            f"{int(np.isclose(df['scale'], 1.0).sum())}."]


def knode_section(study: Study, show: Display) -> list[str]:
    """Motor-aware KNODE-MPC against motor-aware nominal MPC and 12-state KNODE-MPC, per
    tau_m: RMSE, diverged, and the improvements with intervals."""
    df = flights(study)
    if df.empty:
        return []
    primary = str(study.meta.get("primary") or "knode_rotorpy")
    base = str(study.meta.get("baseline") or "nominal")
    lines = ["| tau_m [s] | MPC | model | RMSE [cm] | diverged |", "|---|---|---|---|---|"]
    for (tau, mpc, model), g in sorted(df.groupby(["tau", "motor", "model"])):
        lines.append(f"| {fmt(tau, 3)} | {MPCS[mpc]} | {show.mpc_label(model)} | {_med(g)} | "
                     f"{_div(g)} |")
    facts = []
    learned = sorted(m for m in df["model"].unique() if m != base)
    for tau, g in sorted(df.groupby("tau")):
        aware_n = g[(g["motor"] == "first_order") & (g["model"] == base)]
        for model in learned:
            aware_k = g[(g["motor"] == "first_order") & (g["model"] == model)]
            held_k = g[(g["motor"] == "none") & (g["model"] == model)]
            both_fly = not held_k["bad"].any() and not aware_k["bad"].any()
            facts.append(f"- tau_m = {fmt(tau, 3)} s, motor-aware {show.mpc_label(model)}: "
                         f"against motor-aware nominal MPC {_improvement(aware_k, aware_n)}; "
                         f"against the 12-state {show.mpc_label(model)} "
                         f"{_improvement(aware_k, held_k)} "
                         + ("(both fly)." if both_fly else
                            f"(the 12-state one diverged on {_div(held_k)})."))
    seeds = sorted(int(s) for s in df[df["model"] == primary]["seed"].unique())
    return ["", f"### {study.meta.get('title') or 'Motor-aware against 12-state KNODE-MPC'}",
            "", f"KNODE-MPC trained on RotorPy as shipped (its training flights flown by the "
            f"motor-aware nominal MPC; seeds {', '.join(map(str, seeds))}): "
            f"{show.mpc_label(primary)} reads the velocity only, trained on the MPC's commands "
            "as today; a variant that reads the motor states reads the rotors' wrench too, "
            "trained on the wrench of the rotors' actual speeds. Each with the 12-state and "
            "the motor-aware MPC, beside nominal MPC. Improvements: RMSE, 100 (1 - A / B) % "
            "with the 95 % bootstrap interval over cells and seeds (a diverged flight's RMSE "
            "is over the flight until then).", "", *lines, "", *facts]


def real_section(study: Study) -> list[str]:
    """12-state and motor-aware nominal MPC on our plant with the real vehicle's fitted lag."""
    df = flights(study)
    if df.empty:
        return []
    lines = ["| trajectory | speed [m/s] | 12-state: RMSE [cm], diverged | motor-aware: RMSE "
             "[cm], diverged |", "|---|---|---|---|"]
    for (traj, speed), g in sorted(df.groupby(["traj", "speed"])):
        cols = [f"{_med(g[g['motor'] == m])}, {_div(g[g['motor'] == m])}" for m in MPCS]
        lines.append(f"| {traj} | {fmt(speed, 1)} | " + " | ".join(cols) + " |")
    held, aware = df[df["motor"] == "none"], df[df["motor"] == "first_order"]
    return ["", f"### {study.meta.get('title') or 'The real vehicle lag'}", "",
            "The Crazyflie 2.1 Brushless of the real flights (vehicle=crazyflie_brushless) on "
            "our drag plant with first-order motors at the lag fitted to its recorded flights "
            "(the motor fit of the real-flights section: its median tau and its delay, "
            "vehicle.motor_tau and vehicle.motor_delay), flown by the 12-state nominal MPC and "
            "by the motor-aware one (its tau and delay the vehicle's, the delay predicted "
            "over). 4 m, 20 s.", "", *lines, "",
            f"- Motor-aware against 12-state: {_improvement(aware, held)} lower RMSE "
            "(95 % interval over cells)."]


def cross_section(study: Study, show: Display) -> list[str]:
    """The cross-plant transfer at the shipped lag: cross_plant's table for this study."""
    if not study.ran:
        return []
    body = cross_plant.section(study, show)
    return [line.replace("## ", "### ", 1) if line.startswith("## ") else line
            for line in body]


def section(studies: Sequence[Study], show: Display, fig_dir: Optional[Path] = None,
            draw: Optional[Callable] = None) -> list[str]:
    """Every motor-lag section, in the report's order (studies: one per SECTIONS entry);
    ``draw``: the lag figure's function (figures.lag_curves), written to fig_dir."""
    get = {st.section: st for st in studies}.get
    lines = []
    if get(SHIPPED_SECTION) is not None and get(SHIPPED_SECTION).ran:
        lines += shipped_section(get(SHIPPED_SECTION), get(REFERENCE_SECTION))
    elif any(st.ran for st in studies):
        lines += ["", "## The MPC against the motor lag"]
    for key, part in ((LAG_SECTION, lambda st: lag_section(st, show, fig_dir, draw)),
                      (KNODE_SECTION, lambda st: knode_section(st, show)),
                      (MISMATCH_SECTION, lambda st: mismatch_section(st, show)),
                      (REAL_SECTION, real_section),
                      (CROSS_SECTION, lambda st: cross_section(st, show))):
        st = get(key)
        if st is not None and st.ran:
            lines += part(st)
    return lines + ([""] if lines else [])
