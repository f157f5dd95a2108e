"""The real-flights section: multi-step prediction of a real Crazyflie (the nano-drone
benchmark's flights and protocol), our rows beside the published table.

Reads the study's metrics (tasks.multistep: MAE per horizon, pooled over the test flights
with block-bootstrap intervals, per flight, and the import's aggregates) and its metadata's
published table (``meta.published``, JSON in study.parquet).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import pandas as pd

from reports.tables import Display, Study

SECTION = "real_flights"
ERRORS = {"position": "m", "velocity": "m/s", "rotation": "rad", "body_rate": "rad/s"}
HORIZONS = (1, 10, 50)


def published(study: Study) -> dict:
    """The study's published table: {source, horizons, rows: {model: {error: [h..., sum]}}}."""
    raw = study.meta.get("published")
    return json.loads(raw) if isinstance(raw, str) and raw else {}


def pooled(study: Study, split: str = "test") -> pd.DataFrame:
    """Pooled rows (traj "all") of the MAE metrics on one split's flights: model, error,
    horizon (-1: the sum), value, lo, hi; a model with several seeds: the median of its
    seeds' values, the interval from the lowest lo to the highest hi (every seed's)."""
    cols = ["model", "error", "horizon", "value", "lo", "hi", "seeds"]
    m = study.metrics
    if m.empty or "horizon" not in m:
        return pd.DataFrame(columns=cols)
    m = m[(m["traj"] == "all") & m["metric"].str.startswith("mae_")].copy()
    if "split" in m:
        m = m[m["split"].fillna("test") == split]
    for c in ("lo", "hi"):
        m[c] = m[c] if c in m else np.nan
    m["error"] = m["metric"].str.removeprefix("mae_").str.removesuffix("_sum")
    m["horizon"] = np.where(m["metric"].str.endswith("_sum"), -1,
                            m["horizon"].fillna(-1).astype(int))
    out = (m.groupby(["model", "error", "horizon"], sort=False)
           .agg(value=("value", "median"), lo=("lo", "min"), hi=("hi", "max"),
                seeds=("seed", "nunique")).reset_index())
    return out[cols]


def best_on_validation(study: Study, models: list[str]) -> Optional[str]:
    """Our model with the lowest summed position and velocity MAE on the validation
    flights, each over the hold row's (the median over a model's seeds); None without
    validation rows."""
    val = pooled(study, "val")
    score = {}
    for model in models:
        parts = []
        for error in ("position", "velocity"):
            own = val[(val.model == model) & (val.error == error) & (val.horizon == -1)]
            hold = val[(val.model == "hold") & (val.error == error) & (val.horizon == -1)]
            if own.empty or hold.empty:
                break
            parts.append(float(own.value.iloc[0]) / float(hold.value.iloc[0]))
        if len(parts) == 2:
            score[model] = sum(parts)
    return min(score, key=score.get) if score else None


def verdict(rows: pd.DataFrame, pub: dict, best: str, show: Display) -> list[str]:
    """Whether ``best`` beats the best published row at h = 50 and on the summed MAE for
    position and velocity, its 95 % interval clear of the published value, and both of our
    physics rows at every h >= 10 on position, velocity and rotation."""
    out = [f"- The best of our models on the validation flights (summed position and "
           f"velocity MAE over the hold row's): **{show.label(best)}**."]
    names = list(pub.get("rows", {}))
    for error in ("position", "velocity"):
        for h, index, what in ((50, 2, "h = 50"), (-1, 3, "the summed MAE")):
            ours = rows[(rows.model == best) & (rows.error == error) & (rows.horizon == h)]
            values = {n: pub["rows"][n][error][index] for n in names if pub["rows"][n].get(error)}
            if ours.empty or not values:
                continue
            top = min(values, key=values.get)
            r = ours.iloc[0]
            clear = bool(np.isfinite(r.hi) and r.hi < values[top])
            out.append(f"- {error.capitalize()}, {what}: ours {r.value:.4g} [{r.lo:.4g}, "
                       f"{r.hi:.4g}] against the best published row ({top}) {values[top]:.4g}:"
                       + (" better, the interval clear of it." if clear else
                          (" better, but the interval reaches it." if r.value < values[top]
                           else f" not better ({100 * (r.value / values[top] - 1):+.1f} %).")))
    worse = []
    for error in ("position", "velocity", "rotation"):
        own = rows[(rows.model == best) & (rows.error == error) & (rows.horizon >= 10)]
        for phys in ("physics_rates_held", "physics"):
            ref = rows[(rows.model == phys) & (rows.error == error) & (rows.horizon >= 10)]
            if own.empty or ref.empty:
                continue
            merged = own.merge(ref, on="horizon", suffixes=("", "_ref"))
            lost = merged[merged.value >= merged.value_ref]
            if len(lost):
                worse.append(f"{error} against {show.label(phys)} at {len(lost)} horizons")
    out.append("- Against both of our physics rows at every h >= 10 (position, velocity, "
               "rotation): " + ("better everywhere." if not worse else
                                "not better for " + "; ".join(worse) + "."))
    return out


def _cell(rows: pd.DataFrame, model: str, error: str, h: int) -> str:
    sel = rows[(rows.model == model) & (rows.error == error) & (rows.horizon == h)]
    if sel.empty:
        return "n/a"
    r = sel.iloc[0]
    digits = 2 if h == -1 else 4
    ci = (f" [{r.lo:.{digits}f}, {r.hi:.{digits}f}]"
          if "lo" in r and np.isfinite(r.get("lo", np.nan)) else "")
    return f"{r.value:.{digits}f}{ci}"


def table_lines(rows: pd.DataFrame, pub: dict, models: list[str], show: Display) -> list[str]:
    """One table per error: our models (with 95 % intervals), then the published rows."""
    out = []
    for error, unit in ERRORS.items():
        out += ["", f"**{error.replace('_', ' ')}** MAE [{unit}]: h = 1 / 10 / 50 samples "
                f"(10 ms each) and summed over h = 1...50", "",
                "| model | h = 1 | h = 10 | h = 50 | sum |", "|---|---|---|---|---|"]
        for model in models:
            seeds = rows[(rows.model == model) & (rows.error == error)]["seeds"]
            tag = f", {int(seeds.max())} seeds" if len(seeds) and seeds.max() > 1 else ""
            out.append(f"| {show.label(model)} (ours{tag}) | "
                       + " | ".join(_cell(rows, model, error, h) for h in (*HORIZONS, -1))
                       + " |")
        for name, values in pub.get("rows", {}).items():
            v = values.get(error)
            if v:
                out.append(f"| {name}, {pub.get('source', 'published')} | "
                           + " | ".join(f"{x:.4f}" for x in v[:-1]) + f" | {v[-1]:.2f} |")
    return out


def _ratio(rows: pd.DataFrame, model: str, pub_row: Optional[list], error: str, h: int,
           index: int) -> float:
    sel = rows[(rows.model == model) & (rows.error == error) & (rows.horizon == h)]
    if sel.empty or not pub_row:
        return float("nan")
    return float(sel.iloc[0].value) / float(pub_row[index]) - 1.0


def checks(rows: pd.DataFrame, pub: dict) -> list[str]:
    """Computed sentences: our hold row against the published naive row (h = 1, 10, 50,
    sum; position, velocity, rotation), our rates-held physics against the published
    physics row (h = 10, 50), and whether the rates-held row's body-rate errors equal the
    hold row's, as the published physics row's equal its naive row's."""
    prow = pub.get("rows", {})
    naive = next((v for k, v in prow.items() if k.startswith("naive")), None)
    physics = prow.get("physics")
    out = []
    if naive is not None and "hold" in set(rows.model):
        dev = [abs(_ratio(rows, "hold", naive.get(e), e, h, i))
               for e in ("position", "velocity", "rotation")
               for i, h in enumerate((*HORIZONS, -1))]
        worst = float(np.nanmax(dev))
        out.append(f"- Import sanity: our hold row differs from the published naive row by "
                   f"at most {100 * worst:.1f} % (position, velocity, rotation at h = 1, 10, "
                   f"50 and summed; the target is 10 %: {'met' if worst <= 0.10 else 'not met'}).")
    if physics is not None and "physics_rates_held" in set(rows.model):
        dev = [abs(_ratio(rows, "physics_rates_held", physics.get(e), e, h, i))
               for e in ("position", "velocity", "rotation")
               for i, h in ((1, 10), (2, 50))]
        worst = float(np.nanmax(dev))
        out.append(f"- Physics: our rates-held physics differs from the published physics row "
                   f"by at most {100 * worst:.1f} % at h = 10 and 50 (position, velocity, "
                   f"rotation; the target is 30 %: {'met' if worst <= 0.30 else 'not met'}).")
        held = rows[(rows.model == "physics_rates_held") & (rows.error == "body_rate")]
        hold = rows[(rows.model == "hold") & (rows.error == "body_rate")]
        if len(held) and len(hold):
            same = np.allclose(held.sort_values("horizon").value.to_numpy(),
                               hold.sort_values("horizon").value.to_numpy(), rtol=0, atol=0)
            driven = rows[(rows.model == "physics") & (rows.error == "body_rate")
                          & (rows.horizon == 50)]
            worse = (f" Driven by the mixer's torques instead (our 'physics' row), the body "
                     f"rates' h = 50 error is {float(driven.value.iloc[0]) / float(hold[hold.horizon == 50].value.iloc[0]):.1f}x the hold row's."
                     if len(driven) and (hold.horizon == 50).any() else "")
            out.append("- Body rates: our rates-held row's body-rate errors "
                       + ("equal our hold row's exactly" if same else "differ from our hold "
                          "row's") + ", as the published physics row's equal its naive row's: "
                       "a physics model that holds the body rates predicts them as the naive "
                       "model does." + worse)
    return out


def data_lines(study: Study, rows: pd.DataFrame, pub: dict) -> list[str]:
    """The import's aggregates: lags, repeats, spikes, and the data's own h = 1 floor."""
    m = study.metrics
    facts = m[m["metric"].str.startswith("data_")] if len(m) else m
    if facts.empty:
        return []
    one = facts[facts["job_model"] == facts["job_model"].iloc[0]] if "job_model" in facts \
        else facts
    per = one.pivot_table(index="traj", columns="metric", values="value", aggfunc="first")
    vehicle = per.loc["vehicle"].dropna().to_dict() if "vehicle" in per.index else {}
    per = per.drop(index="vehicle", errors="ignore")
    out = ["", "What the import measured (aggregates per flight, all 21 flights):"]
    if "data_imu_lag" in per:
        weak = int(per.get("data_imu_lag_weak", pd.Series(dtype=float)).fillna(0).sum())
        out.append(f"- Alignment of the rotor speeds to the IMU's thrust proxy (imu_lag): "
                   f"{int(per.data_imu_lag.min())} to {int(per.data_imu_lag.max())} samples "
                   f"(median {per.data_imu_lag.median():.0f}); correlation peak "
                   f"{per.data_imu_lag_peak.min():.2f}-{per.data_imu_lag_peak.max():.2f}; "
                   f"{weak} flight(s) below 0.3 took the others' median.")
    if "data_repeats_row_pct" in per:
        out.append(f"- Repeated rows (rows resampled from asynchronous messages): whole rows "
                   f"{per.data_repeats_row_pct.min():.1f}-{per.data_repeats_row_pct.max():.1f} %"
                   f" per flight; state {per.data_repeats_state_pct.min():.1f}-"
                   f"{per.data_repeats_state_pct.max():.1f} %, motors "
                   f"{per.data_repeats_motors_pct.min():.1f}-{per.data_repeats_motors_pct.max():.1f}"
                   f" %, commands {per.data_repeats_commands_pct.min():.1f}-"
                   f"{per.data_repeats_commands_pct.max():.1f} %. No rollout starts on a "
                   "repeated state row.")
    if "data_spikes" in per:
        out.append(f"- Motor spikes (the upstream rule): {int(per.data_spikes.sum())} samples "
                   f"flagged; missing ERPM samples filled: {int(per.data_missing.sum())}.")
    if "data_step_residual" in per:
        test = facts[(facts["metric"] == "data_step_residual")
                     & (facts["split"].fillna("test") == "test" if "split" in facts else True)]
        res = test.groupby("traj")["value"].first()
        ours = rows[(rows.model == "physics_rates_held") & (rows.error == "position")
                    & (rows.horizon == 1)]
        theirs = pub.get("rows", {}).get("physics", {}).get("position")
        gap = (f" Our rates-held physics row's h = 1 position error is "
               f"{1e3 * (float(ours.value.iloc[0]) - theirs[0]):.1f} mm above the published "
               "physics row's." if len(ours) and theirs else "")
        out.append(f"- The data's own floor at h = 1: on the test flights a recorded position "
                   f"step differs from v dt by {1e3 * res.mean():.1f} mm on average (repeated "
                   "rows included; the dataset's README measures about 2 mm on the authors' "
                   "processed, aligned square files, which have no repeats), an error no model "
                   f"that integrates the recorded velocity can remove at h = 1.{gap}")
    return out + fit_lines(per, vehicle)


def fit_lines(per: pd.DataFrame, vehicle: dict) -> list[str]:
    """Sentences on the fits of the vehicle and its motors (plants.nanodrone_fits)."""
    out = []
    if "data_thrust_k_imu" in per:
        k = vehicle.get("data_vehicle_k_thrust", float("nan"))
        out.append(f"- Thrust coefficient from sum Omega^2: {per.data_thrust_k_imu.median():.3g} "
                   f"N/(rad/s)^2 against the IMU's specific force (R^2 "
                   f"{per.data_thrust_r2_imu.min():.2f}-{per.data_thrust_r2_imu.max():.2f}), "
                   f"{per.data_thrust_k_dv.median():.3g} against the velocity change (R^2 "
                   f"{per.data_thrust_r2_dv.min():.2f}-{per.data_thrust_r2_dv.max():.2f}); "
                   f"medians over flights, the vehicle file's {k:.3g} "
                   f"({100 * (per.data_thrust_k_dv.median() / k - 1):+.1f} % from the "
                   "velocity fit).")
    if "data_torque_r2_x" in per:
        r2 = {a: per[f"data_torque_r2_{a}"] for a in "xyz"}
        jzz = vehicle.get("data_vehicle_Jzz", float("nan"))
        cand = {c.removeprefix("data_torque_r2_z_jzz_"): per[c] for c in per
                if c.startswith("data_torque_r2_z_jzz_")}
        best = max(cand, key=lambda c: cand[c].median()) if cand else None
        out.append("- Torques: R^2 of the mixer's torque against J omega_dot + omega x J "
                   "omega (omega_dot by central differences over +-1 sample, no fitted gain), "
                   "per flight: " + ", ".join(f"{a} {r2[a].min():.2f} to {r2[a].max():.2f}"
                                              for a in "xyz")
                   + f" (Jzz = {jzz:.3g} kg m^2). The rotor speeds explain little of the "
                   "angular acceleration (R^2 below 0: worse than the mean), as the dataset's "
                   "README measured."
                   + (" Yaw inertia by fit, the z-axis R^2 (median over flights): "
                      + ", ".join(f"{c}'s Jzz {v.median():.3f}" for c, v in cand.items())
                      + f": {best}'s fits better (neither explains the yaw torque)."
                      if best else ""))
    if "data_motor_tau" in per:
        delays = per.data_motor_delay.round().astype(int).value_counts()
        out.append(f"- Motors (command x battery voltage -> rotor speed, a static map then a "
                   f"first-order lag and a delay, idle and saturation left out): tau "
                   f"{1e3 * per.data_motor_tau.median():.0f} ms (median; "
                   f"{1e3 * per.data_motor_tau.min():.0f}-{1e3 * per.data_motor_tau.max():.0f}"
                   f" ms), a delay of {int(delays.idxmax())} sample(s) on {int(delays.max())} "
                   f"of {len(per)} flights, R^2 {per.data_motor_r2.min():.2f}-"
                   f"{per.data_motor_r2.max():.2f} (the static map alone: "
                   f"{per.data_motor_r2_static.min():.2f}-{per.data_motor_r2_static.max():.2f})"
                   ". This is the motors' own lag, not the import's imu_lag alignment "
                   "(vehicle=crazyflie_brushless carries the median tau and the delay: "
                   "motor_tau, motor_delay). Per flight:")
        out += ["", "| flight | tau [ms] | delay [samples of 10 ms] | R^2 | R^2, static map "
                "alone |", "|---|---|---|---|---|"]
        out += [f"| {flight} | {1e3 * row.data_motor_tau:.1f} | {int(round(row.data_motor_delay))}"
                f" | {row.data_motor_r2:.3f} | {row.data_motor_r2_static:.3f} |"
                for flight, row in per.sort_index().iterrows()]
        out.append("")
    return out


def spread_lines(study: Study, models: list[str], show: Display) -> list[str]:
    """Per test flight: position MAE at h = 50 of each model (the spread across flights; the
    median of a model's seeds)."""
    m = study.metrics
    sel = m[(m["metric"] == "mae_position") & (m["horizon"] == 50) & (m["traj"] != "all")]
    if "split" in sel:
        sel = sel[sel["split"].fillna("test") == "test"]
    if sel.empty:
        return []
    # a model with several seeds: the median of its seeds
    wide = sel.pivot_table(index="model", columns="traj", values="value", aggfunc="median")
    flights = list(wide.columns)
    out = ["", "Per test flight, position MAE at h = 50 [m]:", "",
           "| model | " + " | ".join(f.replace("_20251017", "") for f in flights) + " |",
           "|---|" + "---|" * len(flights)]
    for model in models:
        if model in wide.index:
            out.append(f"| {show.label(model)} | "
                       + " | ".join(f"{wide.loc[model, f]:.4f}" for f in flights) + " |")
    return out


def section(study: Study, fig_dir: Path, show: Display, curves: Callable,
            absent: Optional[str] = None) -> list[str]:
    """The section's lines; ``curves``: the figure of error against horizon (figures.py);
    ``absent``: why the study did not run (the pipeline's record), if it did not."""
    title = study.meta.get("title") or "Real flights"
    lines = ["", f"## {title}", ""]
    if not study.ran:
        return lines + [f"Not run here: {absent or 'the study has no results'}. The section "
                        "needs the nano-drone flights (set KNODE_BENCH_REAL_DATA, or "
                        "`make real-data`)."]
    pub = published(study)
    rows = pooled(study)
    models = study.models()
    lines += ["Open-loop prediction of a real Crazyflie 2.1 Brushless from every valid start "
              "sample of the four held-out melon flights, h = 1...50 samples (0.5 s) ahead on "
              "the recorded rotor speeds, models integrating the quaternion rigid body (the "
              "benchmark's protocol and split). Our rows carry block-bootstrap 95 % intervals "
              "(test flights x blocks of 50 start points); the published rows are the "
              "benchmark's own, on data processed differently (their alignment to simulated "
              "references and offset removal cannot be reproduced from the raw files)."]
    lines += checks(rows, pub)
    best = best_on_validation(study, [m for m in models if m != "hold"])
    if best is not None:
        lines += verdict(rows, pub, best, show)
    lines += table_lines(rows, pub, models, show)
    path = fig_dir / "real_flights_horizon.png"
    curves(study.metrics, pub, models, show, path)
    lines += ["", f"![error against horizon](figures/{path.name})"]
    lines += spread_lines(study, models, show)
    lines += data_lines(study, rows, pub)
    lines += ["", recipe_sentence(rows, models, show), ""]
    return lines


def recipe_sentence(rows: pd.DataFrame, models: list[str], show: Display) -> str:
    """Whether the paper's recipe improves multi-step prediction on these flights: its
    summed MAE against the physics it is built on (the nominal rigid body, 'physics') and
    the best physics row, per error."""
    paper = [m for m in models if show.is_paper(m)]
    if not paper:
        return ("The paper's recipe: no KNODE model in the paper's recipe ran on these "
                "flights, so whether it improves multi-step prediction here is not measured.")
    m = paper[0]
    parts = []
    for error in ERRORS:
        own = rows[(rows.model == m) & (rows.error == error) & (rows.horizon == -1)]
        refs = {p: rows[(rows.model == p) & (rows.error == error) & (rows.horizon == -1)]
                for p in ("physics", "physics_rates_held")}
        if own.empty or any(r.empty for r in refs.values()):
            continue
        v = float(own.value.iloc[0])
        parts.append(f"{error.replace('_', ' ')} {v / float(refs['physics'].value.iloc[0]):.2f}x"
                     f" / {v / float(refs['physics_rates_held'].value.iloc[0]):.2f}x")
    return (f"The paper's recipe ({show.label(m)}) on real flights, summed MAE over the "
            f"physics it corrects / over the rates-held physics: {', '.join(parts)} (below "
            "1: it improves multi-step prediction; closed loop is not tested on real flights).")
