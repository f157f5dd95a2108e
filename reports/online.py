"""The online-adaptation section: tracking after an in-flight change of the plant.

Reads the study's metrics (``pre_rmse``, ``post_rmse``, ``peak_error``, ``recovery_s``,
``recovered``, ``after_s``, ``event_time``, ``update_ms_median``; evaluation.metrics
event_metrics) and each job's ``steps.parquet`` for the error over time. A flight that has
not recovered by its end counts, for the recovery statistics, as recovering at the end of
the flight (``after_s``): a lower bound, marked with ">=".
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np
import pandas as pd

from reports import stats
from reports.tables import Display, Study, metrics_wide, override_value
from reports.text import fmt

SECTION = "online_adaptation"
NAMES = ("pre_rmse", "post_rmse", "peak_error", "recovery_s", "recovered", "recovery_strict_s",
         "recovered_strict", "after_s", "event_time", "update_ms_median", "online_updates",
         "recovery_factor", "recovery_floor", "recovery_window_s")
BEFORE_S, AFTER_S = 3.0, 12.0  # s around the event that the figure shows


def event_table(study: Study) -> pd.DataFrame:
    """One row per run: event, traj, model, seed and the event metrics (recovery_s of a run
    that did not recover = its after_s, with censored = True)."""
    wide = metrics_wide(study.metrics, NAMES)
    if wide.empty:
        return wide.assign(event=[], censored=[])
    wide = wide.copy()
    wide["event"] = [override_value(j, "event") for j in wide["job"]]
    wide = wide[wide["event"].notna()]
    for name in NAMES:
        if name not in wide:
            wide[name] = np.nan
    wide["censored"] = wide["recovered"] < 0.5
    wide["recovery_s"] = np.where(wide["censored"], wide["after_s"], wide["recovery_s"])
    wide["censored_strict"] = wide["recovered_strict"] < 0.5
    wide["recovery_strict_s"] = np.where(wide["censored_strict"], wide["after_s"],
                                         wide["recovery_strict_s"])
    return wide


def _samples(df: pd.DataFrame, model: str, metric: str) -> list[np.ndarray]:
    """Per-cell (trajectory) samples over seeds of one model's metric."""
    sel = df[df["model"] == model]
    return [g[metric].to_numpy(float) for _, g in sorted(sel.groupby("traj"))]


def _recovery(df: pd.DataFrame) -> str:
    """Median recovery time [s] over runs; '>=' when the median run had not recovered."""
    if df.empty:
        return "n/a"
    v = df["recovery_s"].to_numpy(float)
    med = float(np.median(v))
    censored = bool(np.median(np.where(df["censored"], np.inf, v)) == np.inf)
    return (">= " if censored else "") + fmt(med, 1)


def model_rows(table: pd.DataFrame, models: list[str], show: Display) -> list[str]:
    """Per event and model: pre/post RMSE, peak, recovered share and recovery time."""
    lines = ["| event | MPC | RMSE before [cm] | RMSE after [cm] | peak after [cm] | "
             "recovered | recovery [s] | recovered, 2x pre only |",
             "|---|---|---|---|---|---|---|---|"]
    for event, ev in table.groupby("event", sort=False):
        for model in models:
            sel = ev[ev["model"] == model]
            if sel.empty:
                continue
            lines.append(
                f"| {event} | {show.mpc_label(model)} | {fmt(100 * sel['pre_rmse'].median(), 2)} "
                f"| {fmt(100 * sel['post_rmse'].median(), 2)} | "
                f"{fmt(100 * sel['peak_error'].median(), 1)} | "
                f"{int((~sel['censored']).sum())}/{len(sel)} | {_recovery(sel)} | "
                f"{int((~sel['censored_strict']).sum())}/{len(sel)} |")
    return lines


def pairs(study: Study) -> list[tuple[str, str]]:
    """(online, offline) model pairs to compare: meta ``pairs``, else (primary, rival)."""
    given = study.meta.get("pairs")  # a list (from parquet: an array of arrays)
    if given is not None and len(given):
        return [(str(a), str(b)) for a, b in given]
    return [(str(study.meta.get("primary") or "knode_online"),
             str(study.meta.get("rival") or "knode"))]


def comparison(table: pd.DataFrame, primary: str, rival: str) -> pd.DataFrame:
    """Per event, ``primary`` (online) against ``rival`` (offline): the reduction of the
    post-event RMSE and of the recovery time, % with 95 % bootstrap intervals over cells
    and seeds (reports.stats), and whether the primary recovers faster: "yes" when the
    recovery-time reduction's interval lies above 0, "median only" when only its median
    does, else "no"."""
    rows = []
    for event, ev in table.groupby("event", sort=False):
        if not ({primary, rival} <= set(ev["model"])):
            continue
        err = stats.improvement(_samples(ev, primary, "post_rmse"), _samples(ev, rival, "post_rmse"))
        rec = stats.improvement(_samples(ev, primary, "recovery_s"),
                                _samples(ev, rival, "recovery_s"))
        a, b = ev[ev["model"] == primary], ev[ev["model"] == rival]
        # faster: the recovery-time reduction's interval lies above 0; a lower median alone
        # (interval reaching 0) is "median only"
        median_faster = float(np.median(a["recovery_s"])) < float(np.median(b["recovery_s"]))
        faster = "yes" if rec.lo > 0 else ("median only" if median_faster else "no")
        rows.append({"event": event, "primary": primary, "rival": rival,
                     "rmse_gain": err.value, "rmse_lo": err.lo,
                     "rmse_hi": err.hi, "rmse_p": err.p_better, "recovery_gain": rec.value,
                     "recovery_lo": rec.lo, "recovery_hi": rec.hi,
                     "recovered": int((~a["censored"]).sum()), "runs": len(a),
                     "rival_recovered": int((~b["censored"]).sum()), "faster": faster})
    return pd.DataFrame(rows)


def curves(study: Study, table: pd.DataFrame) -> dict[str, dict[str, pd.DataFrame]]:
    """event -> model -> (tau s since the event, median and quartiles of the position error
    m over the runs) from the jobs' steps.parquet."""
    out: dict[str, dict[str, list]] = {}
    for row in table.itertuples():
        path = study.root / str(row.job) / "steps.parquet" if study.root is not None else None
        if path is None or not path.exists():
            continue
        st = pd.read_parquet(path, columns=["t", "x", "y", "z", "ref_x", "ref_y", "ref_z"])
        err = np.linalg.norm(st[["x", "y", "z"]].to_numpy() - st[["ref_x", "ref_y", "ref_z"]]
                             .to_numpy(), axis=1)
        tau = st["t"].to_numpy() - float(row.event_time)
        keep = (tau >= -BEFORE_S) & (tau <= AFTER_S)
        out.setdefault(row.event, {}).setdefault(row.model, []).append(
            pd.Series(err[keep], index=np.round(tau[keep], 6)))
    result = {}
    for event, models in out.items():
        result[event] = {}
        for model, series in models.items():
            frame = pd.concat(series, axis=1)
            result[event][model] = pd.DataFrame({
                "tau": frame.index.to_numpy(float), "median": frame.median(axis=1).to_numpy(),
                "q25": frame.quantile(0.25, axis=1).to_numpy(),
                "q75": frame.quantile(0.75, axis=1).to_numpy()})
    return result


def section(study: Study, fig_dir, show: Display,
            plot: Optional[Callable] = None) -> list[str]:
    """The section's markdown (and its figure, through ``plot``: figures.event_errors)."""
    if not study.ran:
        return []
    table = event_table(study)
    if table.empty:
        return []
    compared = pairs(study)
    models = [m for m in study.models() if m in set(table["model"])]
    seeds = sorted(int(s) for s in table["seed"].unique())
    factor, floor = table["recovery_factor"].median(), table["recovery_floor"].median()
    window = table["recovery_window_s"].median()
    lines = ["", f"## {study.meta.get('title') or 'Online adaptation'}", "",
             f"Each event changes the plant {fmt(table['event_time'].median(), 0)} s into the "
             f"flight (conf/event/); the flights go on for {fmt(table['after_s'].median(), 0)} s "
             f"after it, on {', '.join(sorted(table['traj'].unique()))} at "
             f"{fmt(table['speed'].median(), 2)} m/s, seeds {', '.join(map(str, seeds))} (the "
             "learned models' training seeds). The models were trained before the event, on "
             "the plant without it. RMSE of the position error at the control steps, median "
             f"over trajectories and seeds; recovered: the runs whose {fmt(window, 0)} s "
             f"trailing RMS came back within {fmt(factor, 0)}x their own pre-event RMS or "
             f"{fmt(100 * floor, 1)} cm, whichever is larger, and stayed there to the end "
             f"(last column: within {fmt(factor, 0)}x the pre-event RMS alone, which for a "
             "model flying sub-millimetre before the event is a band of a millimetre or two); "
             "recovery: the median time until then (a run that never recovered counts as "
             "recovering at the end of the flight: '>=', a lower bound).", ""]
    lines += model_rows(table, models, show)
    comp = pd.concat([comparison(table, a, b) for a, b in compared], ignore_index=True)
    if len(comp):
        lines += ["", "Each online model against the offline model it starts from (reduction "
                  "of the post-event RMSE and of the recovery time, % [95 % bootstrap interval "
                  "over trajectories and seeds]; P: the probability that a run of the online "
                  "model has the lower post-event RMSE; recovers faster: yes when the "
                  "recovery-time reduction's interval lies above 0, median only when just its "
                  "median does):", "",
                  "| event | online MPC | offline MPC | RMSE after: reduction | P | "
                  "recovery time: reduction | recovered (online / offline) | "
                  "online recovers faster |", "|---|---|---|---|---|---|---|---|"]
        for r in comp.itertuples():
            lines.append(
                f"| {r.event} | {show.mpc_label(r.primary)} | {show.mpc_label(r.rival)} | "
                f"{fmt(r.rmse_gain)} % [{fmt(r.rmse_lo)}, {fmt(r.rmse_hi)}] | "
                f"{fmt(r.rmse_p, 2)} | {fmt(r.recovery_gain)} % [{fmt(r.recovery_lo)}, "
                f"{fmt(r.recovery_hi)}] | {r.recovered}/{r.runs} / {r.rival_recovered}/{r.runs}"
                f" | {r.faster} |")
    for primary, _ in compared:
        online = table[table["model"] == primary]
        if len(online) and online["update_ms_median"].notna().any():
            lines += ["", f"{show.mpc_label(primary)}: "
                      f"{fmt(online['online_updates'].median(), 0)} updates per flight, each "
                      f"{fmt(online['update_ms_median'].median(), 0)} ms of compute (median, "
                      "measured inside the sweep; `make bench` times one on a quiet machine)."]
    data = curves(study, table)
    if plot is not None and data:
        path = fig_dir / "online_adaptation.png"
        plot(data, path, {m: show.mpc_label(m) for m in models},
             {m: show.colour(m) for m in models})
        lines += ["", "![online adaptation](figures/online_adaptation.png)"]
    return lines + [""]
