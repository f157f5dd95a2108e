"""Build the paper report from study tables: python -m reports.build [--studies DIR] [--out DIR]

Reads only the parquet tables the studies wrote (``<studies>/<study>/jobs.parquet``,
``metrics.parquet`` and the per-job ``steps.parquet`` they list); never runs an experiment.
Writes ``<out>/REPORT.md``, ``<out>/figures/*.png`` and ``<out>/flights.rrd`` (the three
frameworks' Fig. 5 flights side by side).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from reports import figures, physical
from reports.tables import (PAPER_TABLE1, Headline, Study, cell_values, grid_cells,
                            improvement, load_study, nominal_dtw, solve_times, table1)
from reports.text import DIFFERENCES, fmt, headline_rows, table1_rows

STUDIES = ("train_models", "open_loop_grid", "closed_loop_grid", "fig5_trajectories",
           "sample_complexity", "physical_models", physical.STUDY)
LEARNED = ("gp", "knode", "knode_paper")  # knode_paper: the paper's own recipe, beside ours
BUDGET_MS = 50.0  # s per MPC step at 20 Hz: the real-time budget


def _learned_cells(study: Study, normaliser=None, seed=None) -> dict[str, pd.DataFrame]:
    cells = grid_cells(study)
    present = set(study.jobs["model"].dropna()) if study.ran else set()
    return {m: cell_values(study, m, cells, normaliser, seed) for m in LEARNED if m in present}


KNODE_VARIANTS = (("knode", ""), ("knode_paper", " paper recipe"))  # (model, label suffix)


def _improvements(ol: dict | None, cl: dict | None) -> list[Headline]:
    """The paper's headlines (KNODE = model=knode), then the same for the paper's recipe."""
    out: list[Headline] = []
    if ol is not None and {"gp", "knode"} <= set(ol):
        lem = {m: df[df["traj"] == "lemniscate"] for m, df in ol.items()}
        out.append(improvement(ol["gp"], None, "open_gp_vs_nominal", "open loop, GP vs nominal"))
        for model, tag in (v for v in KNODE_VARIANTS if v[0] in ol):
            out += [improvement(ol[model], None, "open_knode_vs_nominal",
                                f"open loop, KNODE{tag} vs nominal"),
                    improvement(ol[model], ol["gp"], "open_knode_vs_gp",
                                f"open loop, KNODE{tag} vs GP (all cells)"),
                    improvement(lem[model], lem["gp"], "open_knode_vs_gp_lemniscate",
                                f"open loop, KNODE{tag} vs GP (lemniscates)")]
    if cl is not None and {"gp", "knode"} <= set(cl):
        for model, tag in (v for v in KNODE_VARIANTS if v[0] in cl):
            out += [improvement(cl[model], None, "closed_knode_vs_nominal",
                                f"closed loop, KNODE-MPC{tag} vs nominal MPC"),
                    improvement(cl[model], cl["gp"], "closed_knode_vs_gp",
                                f"closed loop, KNODE-MPC{tag} vs GP-MPC")]
    return out


def _seeds(study: Study) -> list[int]:
    """The study's seeds when it has several (per-seed values are shown then), else []."""
    seeds = sorted({int(s) for s in study.jobs["seed"].dropna()}) if study.ran else []
    return seeds if len(seeds) > 1 else []


def headlines(open_loop: Study, closed: Study) -> list[Headline]:
    """The paper's headline improvements over all seeds, with each seed's own value."""
    nominal = nominal_dtw(closed) if closed.ran else None
    ol = _learned_cells(open_loop) if open_loop.ran else None
    cl = _learned_cells(closed, nominal) if closed.ran else None
    heads = _improvements(ol, cl)
    per_seed: dict[str, list[float]] = {h.note: [] for h in heads}
    for seed in _seeds(open_loop):
        for h in _improvements(_learned_cells(open_loop, None, seed), None):
            per_seed[h.note].append(h.measured)
    for seed in _seeds(closed):
        for h in _improvements(None, _learned_cells(closed, nominal, seed)):
            per_seed[h.note].append(h.measured)
    return [replace(h, per_seed=tuple(per_seed[h.note])) for h in heads]


def failures(studies: dict[str, Study]) -> pd.DataFrame:
    """Every job that is not ok, every flight that diverged or has a non-finite DTW, and
    every flight with failed MPC solves (those keep their cells: the fallback flew on)."""
    rows = []
    for name, st in studies.items():
        bad = st.jobs[st.jobs["status"] != "ok"] if st.ran else st.jobs
        for job in bad.itertuples():
            rows.append({"study": name, "job": job.overrides, "status": job.status,
                         "error": job.error})
        m = st.metrics
        if m.empty:
            continue
        checks = (("diverged", lambda v: v > 0, "diverged",
                   "the plant left the flight envelope; cell left out"),
                  ("dtw_3d", lambda v: ~np.isfinite(v), "non-finite",
                   "DTW is not finite; cell left out"),
                  ("failed_solves", lambda v: v > 0, "solver failures",
                   "MPC steps that failed and flew the shifted previous plan"))
        for metric, test, status, why in checks:
            sel = m[m["metric"] == metric]
            for job in sel[test(sel["value"].to_numpy(float))].itertuples():
                extra = f" ({int(job.value)} steps)" if metric == "failed_solves" else ""
                rows.append({"study": name, "job": job.job, "status": status,
                             "error": why + extra})
    return pd.DataFrame(rows, columns=["study", "job", "status", "error"])


def _fig5_flights(study: Study) -> dict[str, pd.DataFrame]:
    flights = {}
    if not study.ran:
        return flights
    ok = study.jobs[(study.jobs["status"] == "ok")].sort_values("seed")
    for model in ("nominal", "gp", "knode", "knode_paper"):
        sel = ok[ok["model"] == model]
        if len(sel):
            path = study.root / str(sel.iloc[0]["job"]) / "steps.parquet"
            if path.exists():
                flights[model] = pd.read_parquet(path)
    return flights


def write_recording(flights: dict[str, pd.DataFrame], path: Path) -> Path:
    """The three frameworks' flights side by side in one rerun recording."""
    import rerun as rr

    rec = rr.RecordingStream(application_id="knode_bench_report", recording_id="fig5")
    rec.save(str(path))
    ref = next(iter(flights.values()))
    rec.log("world/reference", rr.LineStrips3D([ref[["ref_x", "ref_y", "ref_z"]].to_numpy()],
                                               colors=[[0, 0, 0]]), static=True)
    colours = {"nominal": [128, 128, 128], "gp": [31, 119, 180], "knode": [214, 39, 40]}
    for model, df in flights.items():
        pos = df[["x", "y", "z"]].to_numpy()
        err = np.linalg.norm(pos - df[["ref_x", "ref_y", "ref_z"]].to_numpy(), axis=1)
        rec.log(f"world/{model}/path", rr.LineStrips3D([pos], colors=[colours.get(model)]),
                static=True)
        idx = [rr.TimeColumn("time", duration=df["t"].to_numpy())]
        rec.send_columns(f"world/{model}/vehicle", indexes=idx,
                         columns=rr.Points3D.columns(positions=pos))
        rec.send_columns(f"errors/{model}_m", indexes=idx,
                         columns=rr.Scalars.columns(scalars=err))
    rec.flush()
    return path


def build(studies_dir: Path, out: Path) -> Path:
    """Write out/REPORT.md, out/figures/*.png, out/flights.rrd from studies_dir's tables."""
    studies = {name: load_study(studies_dir, name) for name in STUDIES}
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    ol, cl = studies["open_loop_grid"], studies["closed_loop_grid"]
    heads = headlines(ol, cl)
    lines = ["# KNODE-MPC reproduction report", "",
             f"Built by `python -m reports.build` from the tables in `{studies_dir}` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; nothing here was typed "
             "in by hand: every number comes from a run listed in a study's `jobs.parquet`.",
             ""]
    commits = sorted({c for st in studies.values() if st.ran and "git_commit" in st.jobs
                      for c in st.jobs["git_commit"].dropna()})
    lines += _run_summary(studies, commits)
    lines += ["## Paper vs measured", "",
              "Improvement = 100 (1 - median A / median B) %, medians over grid cells, each cell "
              "the median over seeds of DTW / nominal's DTW in that cell. IQR: the same "
              "improvement for the 25th-75th percentile cells.", ""]
    lines += headline_rows(heads)
    t1 = table1(studies["sample_complexity"], cl) if studies["sample_complexity"].ran else None
    if t1 is not None:
        lines += ["", "### Table I: sample complexity of KNODE-MPC", ""]
        lines += table1_rows(t1)
        figures.sample_complexity_plot(t1, PAPER_TABLE1, fig_dir / "table1_sample_complexity.png")
        lines += ["", "![Table I](figures/table1_sample_complexity.png)", "",
                  f"Where Table I differs: {DIFFERENCES['table1']}"]
    lines += ["", "## Where we differ, and why", ""]
    for h in heads:
        if "paper recipe" in h.note:
            continue
        if not np.isfinite(h.measured) or abs(h.measured - h.paper) > 10 or (
                h.key.endswith("vs_nominal") and h.key.startswith("open") and h.measured < 80):
            lines.append(f"- **{h.note}**: paper {h.paper:.1f} %, measured {fmt(h.measured)} %. "
                         f"{DIFFERENCES.get(h.key, '')}")
    if any("paper recipe" in h.note for h in heads):
        lines += [f"- **KNODE, the paper's recipe** (`model=knode_paper`): "
                  f"{DIFFERENCES['knode_paper']}"]
    lines += ["", f"- **Training time (Table I)**: {DIFFERENCES['train_s']}", ""]
    lines += _breakdown(ol, cl)
    lines += _figures(studies, fig_dir)
    lines += physical.section(studies[physical.STUDY], fig_dir, figures.physical_bars)
    fails = failures(studies)
    lines += ["## Failures", ""]
    if fails.empty:
        lines.append("None: every job of every study finished, and no flight diverged.")
    else:
        lines.append(f"{len(fails)} job(s) did not give a result; their cells are hatched in "
                     "the figures and left out of the medians above.")
        lines += ["", "| study | job | status | error |", "|---|---|---|---|"]
        lines += [f"| {r.study} | `{r.job}` | {r.status} | {r.error} |"
                  for r in fails.itertuples()]
    report = out / "REPORT.md"
    report.write_text("\n".join(lines) + "\n")
    return report


def _breakdown(ol: Study, cl: Study) -> list[str]:
    """Median normalised error per trajectory and per speed: where the models differ."""
    lines = []
    for title, study, norm, labels in (("open loop", ol, None, figures.MODEL_LABELS),
                                       ("closed loop", cl, "nominal", figures.LABELS)):
        if not study.ran:
            continue
        cells = _learned_cells(study, nominal_dtw(study) if norm else None)
        df = pd.concat(cells.values(), ignore_index=True)
        df = df[df["status"] == "ok"]
        by = df.pivot_table(index="model", columns="speed", values="value", aggfunc="median")
        tr = df.pivot_table(index="model", columns="traj", values="value", aggfunc="median")
        lines += [f"Median DTW / nominal's, {title}, by speed [m/s] and by trajectory:", "",
                  "| model | " + " | ".join(f"{v:g}" for v in by.columns) + " | "
                  + " | ".join(tr.columns) + " |",
                  "|---" * (1 + len(by.columns) + len(tr.columns)) + "|"]
        for model in by.index:
            lines.append(f"| {labels.get(model, model)} | "
                         + " | ".join(fmt(v, 3) for v in by.loc[model]) + " | "
                         + " | ".join(fmt(v, 3) for v in tr.loc[model]) + " |")
        lines.append("")
    return lines


def _run_summary(studies: dict[str, Study], commits: list[str]) -> list[str]:
    lines = ["| study | jobs | ok | failed | missing | compute [s] |", "|---|---|---|---|---|---|"]
    for name, st in studies.items():
        if not st.ran:
            lines.append(f"| {name} | not run | | | | |")
            continue
        counts = st.jobs["status"].value_counts()
        lines.append(f"| {name} | {len(st.jobs)} | {counts.get('ok', 0)} | "
                     f"{counts.get('failed', 0)} | {counts.get('missing', 0)} | "
                     f"{st.jobs['seconds'].fillna(0).sum():.0f} |")
    shown = [f"`{c[:12]}{'-dirty' if c.endswith('-dirty') else ''}`" for c in commits]
    lines += ["", f"Code: commit(s) {', '.join(shown) or 'unknown'} (from the job markers).",
              ""]
    return lines


def _figures(studies: dict[str, Study], fig_dir: Path) -> list[str]:
    lines = ["## Figures", ""]
    ol, cl = studies["open_loop_grid"], studies["closed_loop_grid"]
    if ol.ran:
        figures.heatmaps(_learned_cells(ol), "Open-loop prediction: DTW / nominal (Fig. 3)",
                         fig_dir / "fig3_open_loop.png", figures.MODEL_LABELS)
        lines += ["![Fig. 3](figures/fig3_open_loop.png)", ""]
    if cl.ran:
        figures.heatmaps(_learned_cells(cl, nominal_dtw(cl)),
                         "Closed-loop tracking: DTW / nominal MPC's (Fig. 4)",
                         fig_dir / "fig4_closed_loop.png")
        lines += ["![Fig. 4](figures/fig4_closed_loop.png)", ""]
        times = solve_times(cl)
        if len(times):
            figures.solve_time_plot(times, BUDGET_MS, fig_dir / "solve_times.png")
            lines += ["### Solve time per MPC step across the closed-loop grid", "",
                      "Measured inside the sweep, two jobs at a time on the machine that ran "
                      "it (`make bench` times one flight on a quiet machine). The budget is "
                      f"the control period, {BUDGET_MS:g} ms at 20 Hz.", "",
                      "| framework | median [ms] | p99 [ms] | max [ms] | over budget |",
                      "|---|---|---|---|---|"]
            for model, df in times.groupby("model"):
                v = df["solve_time_ms"].to_numpy(float)
                lines.append(f"| {figures.LABELS.get(model, model)} | {np.median(v):.2f} | "
                             f"{np.percentile(v, 99):.2f} | {v.max():.2f} | "
                             f"{100 * np.mean(v > BUDGET_MS):.3f} % |")
            lines += ["", "![solve times](figures/solve_times.png)", ""]
    flights = _fig5_flights(studies["fig5_trajectories"])
    if flights:
        figures.trajectories_3d(flights, fig_dir / "fig5_trajectories.png")
        write_recording(flights, fig_dir.parent / "flights.rrd")
        lines += ["![Fig. 5](figures/fig5_trajectories.png)", "",
                  "Side by side in rerun: `rerun flights.rrd` (written next to this report).", ""]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--studies", type=Path, default=Path("outputs/studies"))
    parser.add_argument("--out", type=Path, default=Path("reports/paper"))
    args = parser.parse_args(argv)
    if not args.studies.is_dir():
        print(f"error: --studies={args.studies} is not a directory; run the studies first "
              "(make reproduce-paper)", file=sys.stderr)
        return 2
    report = build(args.studies, args.out)
    print(f"report -> {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
