"""Report section for the physical-experiment analog (paper Sec. IV-C, Figs. 6-7).

Reads the study's tables only: one planar DTW per run (scenario x framework x noise seed).
The frameworks are the study's job models; which one is the method, the baseline and the
rival, and which scenario it was trained on, come from the study's metadata
(``primary``, ``baseline``, ``rival``, ``training``); labels and colours from the models'
display blocks. Improvements are 100 (1 - median A / median B) % over runs, as the paper
computes them; the generalisation figure is the combined median over the other scenarios'
runs (reports.stats.pooled_ratio), and beside it the geometric mean of the per-scenario
paired ratios, which weighs every scenario the same (reports.stats.geometric_mean_ratio).
Per scenario the method is set against the baseline and the rival as the median ratio over
runs with the same run seed (paired), each with a 95 % bootstrap interval, in planar DTW
(the paper's metric), 3-D DTW and time-aligned RMSE.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from reports.stats import Ratio, geometric_mean_ratio, paired_ratio, pooled_ratio
from reports.tables import Display, Study

SECTION = "physical_analog"
# (metric, label): the paper's planar DTW first, then 3-D DTW and time-aligned RMSE
METRICS = ("dtw_planar", "dtw_3d", "rmse", "rmse_planar")
METRIC_LABELS = {"dtw_planar": "planar DTW", "dtw_3d": "3-D DTW", "rmse": "RMSE",
                 "rmse_planar": "planar RMSE"}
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
    """One row per finished run: scenario, model (the job's model), seed (the run's),
    model_seed (the learned model's training seed, -1 for none; from jobs.parquet), the
    METRICS, ok (finite, not diverged)."""
    m = study.metrics
    cols = ["scenario", "model", "seed", "model_seed", *METRICS, "diverged", "failed_solves",
            "ok"]
    if m.empty or "scenario" not in m:
        return pd.DataFrame(columns=cols)
    m = m[m["task"] == "cascade"].assign(model=lambda d: d["job_model"]) \
        if "job_model" in m and "task" in m else m
    wide = m.pivot_table(index=["scenario", "model", "seed", "job"], columns="metric",
                         values="value", aggfunc="first").reset_index()
    trained = (study.jobs.set_index("job")["model_seed"] if "model_seed" in study.jobs
               else pd.Series(dtype=float))
    wide["model_seed"] = wide["job"].map(trained).fillna(-1).astype(int)
    for c in ("diverged", "failed_solves"):
        if c not in wide:
            wide[c] = 0.0
    for c in METRICS:
        if c not in wide:
            wide[c] = np.nan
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


def _values(table: pd.DataFrame, model: str, scenarios, metric: str = "dtw_planar"
            ) -> np.ndarray:
    sel = table[(table["model"] == model) & table["scenario"].isin(scenarios) & table["ok"]]
    return sel[metric].to_numpy(float)


def _improvement(a: np.ndarray, b: np.ndarray) -> float:
    if not len(a) or not len(b):
        return float("nan")
    return 100.0 * (1.0 - np.median(a) / np.median(b))


def headlines(table: pd.DataFrame, who: Roles, show: Display = Display({}, {}, {})
              ) -> list[tuple[str, str, float, float, Ratio]]:
    """(key, description, paper %, measured %, the ratio of medians with its interval) for
    the paper's four physical numbers: the training circle's improvement of medians and the
    generalisation scenarios' combined median (their runs pooled), as the paper computes
    them (reports.stats.pooled_ratio)."""
    groups = {"train": (who.training,), "gen": generalisation(table, who)}
    out = []
    for key, note, paper in PAPER:
        grp, _, other = key.partition("_vs_")
        against = who.baseline if other == "nominal" else who.rival
        text = note.format(method=show.mpc_label(who.method),
                           baseline=show.mpc_label(who.baseline), rival=show.mpc_label(who.rival))
        ratio = pooled_ratio([_values(table, who.method, (s,)) for s in groups[grp]],
                             [_values(table, against, (s,)) for s in groups[grp]])
        out.append((key, text, paper, _improvement(_values(table, who.method, groups[grp]),
                                                   _values(table, against, groups[grp])), ratio))
    return out


def generalisation(table: pd.DataFrame, who: Roles) -> tuple[str, ...]:
    """The scenarios other than the training one, in the table's order."""
    return tuple(s for s in dict.fromkeys(table["scenario"]) if s != who.training)


def paired_ratios(table: pd.DataFrame, scenario: str, model: str, base: str,
                  metric: str = "dtw_planar") -> np.ndarray:
    """``metric`` of model / of base for each run seed both ran ok in the scenario."""
    a, b, _ = _pairs(table, scenario, model, base, metric)
    return a / b


def _pairs(table: pd.DataFrame, scenario: str, model: str, base: str,
           metric: str = "dtw_planar") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(model's values, base's, the model's training seed) per run seed both ran ok."""
    sel = table[(table["scenario"] == scenario) & table["ok"]]
    a = sel[sel["model"] == model].set_index("seed")
    b = sel[sel["model"] == base].set_index("seed")[metric]
    common = a.index.intersection(b.index)
    return (a.loc[common, metric].to_numpy(float), b[common].to_numpy(float),
            a.loc[common, "model_seed"].to_numpy(int))


def paired(table: pd.DataFrame, scenario: str, model: str, base: str,
           metric: str = "dtw_planar") -> Ratio:
    """The median paired ratio of model to base in a scenario, with its interval over the
    model's training seeds and then the runs (reports.stats.paired_ratio's clusters)."""
    a, b, trained = _pairs(table, scenario, model, base, metric)
    return paired_ratio(a, b, clusters=trained)


def geometric(table: pd.DataFrame, scenarios, model: str, base: str,
              metric: str = "dtw_planar") -> Ratio:
    """The geometric mean over ``scenarios`` of the median paired ratios, with its interval."""
    return geometric_mean_ratio([_pairs(table, s, model, base, metric) for s in scenarios])


def _r(r: Ratio, digits: int = 3) -> str:
    return "n/a" if not np.isfinite(r.value) else (
        f"{r.value:.{digits}f} [{r.lo:.{digits}f}, {r.hi:.{digits}f}]")


def _pct(r: Ratio) -> str:
    if not np.isfinite(r.value):
        return "n/a"
    v, lo, hi = r.improvement
    return f"{v:.1f} [{lo:.1f}, {hi:.1f}]"


def _f(v: float, digits: int = 1) -> str:
    return "n/a" if not np.isfinite(v) else f"{v:.{digits}f}"


def training_metrics(trained: Sequence[Study], frameworks: Sequence[str]) -> pd.DataFrame:
    """The metrics of the training study that trained any of ``frameworks`` (empty: none)."""
    ours = [st for st in trained if st.ran and "job_model" in st.metrics
            and set(frameworks) & set(st.metrics["job_model"])]
    return ours[0].metrics if ours else pd.DataFrame()


def fit_against_flight(trained: Sequence[Study], table: pd.DataFrame, who: Roles,
                       frameworks: Sequence[str], show: Display) -> list[str]:
    """Each learned framework's validation loss (from the training study that trained the
    section's frameworks, median over training seeds) beside its planar DTW over the
    baseline's on the training circle: whether the better fit to the logs is the better MPC
    (computed; [] without the tables)."""
    m = training_metrics(trained, frameworks)
    if m.empty:
        return []
    loss = m[m["metric"] == "best_val_loss"].groupby("job_model")["value"].median()
    rows = [(f, float(loss[f]), paired(table, who.training, f, who.baseline).value)
            for f in frameworks if f in loss.index]
    rows = [r for r in rows if np.isfinite(r[2])]
    if len(rows) < 2:
        return []
    out = ["", "Fit against flight, learned models with a validation loss (one-step loss on "
           "the held-out log, median over training seeds) and their planar DTW over "
           f"{show.mpc_label(who.baseline)}'s on the training circle (median paired ratio):",
           ""] + [f"- {show.mpc_label(f)}: validation loss {v:.4g}, DTW ratio {r:.3f}"
                  for f, v, r in rows]
    best_fit, best_flight = min(rows, key=lambda r: r[1]), min(rows, key=lambda r: r[2])
    if best_fit[0] != best_flight[0]:
        out += ["", f"The better fit to the logs ({show.mpc_label(best_fit[0])}) is not the "
                f"better MPC ({show.mpc_label(best_flight[0])}): a low one-step loss on the "
                "training circles does not say how the MPC uses the residual."]
    return out


def section(study: Study, fig_dir: Path, bars, show: Display,
            trained: Sequence[Study] = ()) -> list[str]:
    """Markdown of the section (figures drawn by ``bars(stats, table, scenarios, frameworks,
    labels, colours, title, path)``); ``trained``: the training studies (the one that
    trained the section's frameworks gives their validation losses)."""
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
    learned = table[table["model_seed"] >= 0]
    n_trained = int(learned.groupby("model")["model_seed"].nunique().max()) if len(learned) else 0
    gen = [s for s in scen if s != who.training and s in set(table["scenario"])]
    lines += ["RotorPy's Crazyflie (aerodynamics on, 32 g with markers) flown by an MPC that "
              "sends 3-D acceleration commands at the mocap rate (98 Hz) to RotorPy's SE(3) "
              "geometric controller running at 490 Hz, in the calibrated lab "
              "(conf/plant/lab/crazyflie.yaml: trim bias, per-motor thrust spread, battery "
              "level and sag, room airflow and gusts, motor noise, a radio link with jitter, "
              "the on-board controller on the estimated state); poses from an emulated Vicon "
              "(noise, one frame of latency), velocity estimated from positions; models trained on "
              "logs of the 0.5 m and 1 m circles at 0.5 m/s, velocities Butterworth-filtered "
              "(docs/physical_analog.md). Planar DTW of the true path against "
              f"the reference; up to {seeds} run seed(s) (mocap noise and the lab's run "
              "conditions) per framework and scenario"
              + (f", the learned frameworks' runs spread over {n_trained} training seeds "
                 "(intervals draw the training seeds first, then the runs)" if n_trained > 1
                 else "") + "; "
              f"generalisation = the {len(gen)} scenario(s) {', '.join(gen) or 'none'} combined.",
              "", "| paper number | paper [%] | measured [%] [95 % CI] |", "|---|---|---|"]
    for _, note, paper, measured, ratio in headlines(table, who, show):
        _, lo, hi = ratio.improvement
        interval = f" [{lo:.1f}, {hi:.1f}]" if np.isfinite(ratio.value) else ""
        lines.append(f"| {note} | {paper:.1f} | {_f(measured)}{interval} |")
    lines += _reading(table, who, gen, show)
    lines += ["", f"{labels.get(who.method, who.method)} against {labels.get(who.baseline)} in "
              "each scenario (planar DTW, median [25th, 75th percentile] over runs; ratios: the "
              "median over runs with the same run seed, paired, with a 95 % bootstrap "
              "interval):", "",
              "| scenario | " + " | ".join(labels.values())
              + f" | {show.label(who.method)} / {show.label(who.baseline)}, paired [95 % CI] | "
              f"{show.label(who.method)} / {show.label(who.rival)}, paired [95 % CI] | "
              "improvement of medians [%] | runs ok (" + " / ".join(
                  show.label(m) for m in frameworks) + ") |",
              "|---" * (len(frameworks) + 5) + "|"]
    for name, label in scen.items():
        row = {m: st[(st["scenario"] == name) & (st["model"] == m)] for m in frameworks}
        if all(r.empty for r in row.values()):
            lines.append(f"| {label} | not run |" + " |" * (len(frameworks) + 3))
            continue
        cell = {m: (f"{r['median'].iloc[0]:.4f} [{r['q25'].iloc[0]:.4f}, {r['q75'].iloc[0]:.4f}]"
                    if len(r) and r['n'].iloc[0] else "no run") for m, r in row.items()}
        rtxt = (f"{_r(paired(table, name, who.method, who.baseline))} | "
                f"{_r(paired(table, name, who.method, who.rival))}")
        imp = _improvement(_values(table, who.method, (name,)),
                           _values(table, who.baseline, (name,)))
        counts = "/".join(str(int(r["n"].iloc[0])) if len(r) else "0" for r in row.values())
        lines.append(f"| {label} | " + " | ".join(cell.values()) + f" | {rtxt} "
                     f"| {_f(imp)} | {counts} |")
    lines += fit_against_flight(trained, table, who, frameworks, show)
    lines += ["", f"{labels.get(who.method, who.method)} over {labels.get(who.baseline)} in "
              "each metric (median paired ratio [95 % CI]; below 1: the method's error is "
              "lower). Planar DTW is the paper's; 3-D DTW and RMSE also see the height error, "
              "which planar DTW does not.",
              "", "| scenario | " + " | ".join(METRIC_LABELS[m] for m in METRICS) + " |",
              "|---" * (1 + len(METRICS)) + "|"]
    for name, label in scen.items():
        cells = [paired(table, name, who.method, who.baseline, m) for m in METRICS]
        if any(c.n for c in cells):
            lines.append(f"| {label} | " + " | ".join(_r(c) for c in cells) + " |")
    if gen:
        cells = [geometric(table, gen, who.method, who.baseline, m) for m in METRICS]
        lines.append("| generalisation, geometric mean | " + " | ".join(_r(c) for c in cells)
                     + " |")
    train = {s: t for s, t in scen.items() if s == who.training}
    bars(st, table, train, frameworks, labels, colours, "Training circle (Fig. 6)",
         fig_dir / "fig6_physical_training.png")
    bars(st, table, {s: t for s, t in scen.items() if s != who.training}, frameworks, labels,
         colours, "Generalisation (Fig. 7)", fig_dir / "fig7_physical_generalisation.png")
    lines += ["", "![Fig. 6](figures/fig6_physical_training.png)", "",
              "![Fig. 7](figures/fig7_physical_generalisation.png)", ""]
    return lines


def _reading(table: pd.DataFrame, who: Roles, gen: list, show: Display) -> list[str]:
    """The geometric-mean rows beside the paper's pooled median, and which one to read
    (computed: how far the baseline's per-scenario medians are apart)."""
    if not gen:
        return []
    out = []
    for against in (who.baseline, who.rival):
        g = geometric(table, gen, who.method, against)
        out.append(f"| generalisation, {show.mpc_label(who.method)} vs "
                   f"{show.mpc_label(against)}: geometric mean of the {len(gen)} scenarios' "
                   f"paired ratios (ours) | | {_pct(g)} |")
    meds = [np.median(v) for v in (_values(table, who.baseline, (s,)) for s in gen) if len(v)]
    spread = max(meds) / min(meds) if meds and min(meds) > 0 else float("nan")
    pooled = pooled_ratio([_values(table, who.method, (s,)) for s in gen],
                          [_values(table, who.baseline, (s,)) for s in gen]).value
    per = {s: paired(table, s, who.method, who.baseline).value for s in gen}
    per = {s: v for s, v in per.items() if np.isfinite(v)}
    near = min(per, key=lambda s: abs(np.log(per[s] / pooled))) if per and pooled > 0 else None
    out += ["", f"The paper's combined median pools the {len(gen)} generalisation scenarios' "
            f"runs, whose {show.mpc_label(who.baseline)} medians differ by up to "
            f"{_f(spread)}x between scenarios"
            + (f"; its ratio to {show.mpc_label(who.baseline)}, {pooled:.3f}, is close to one "
               f"scenario's, `{near}` ({per[near]:.3f}; the others: "
               + ", ".join(f"`{s}` {v:.3f}" for s, v in per.items() if s != near) + ")"
               if near is not None else "")
            + ". The geometric mean of the per-scenario paired ratios weighs every scenario "
            "the same: read it for \"does the method generalise\"; the pooled median is there "
            "to compare with the paper."]
    return out

