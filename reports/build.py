"""Build the paper report from study tables: python -m reports.build [--studies DIR] [--out DIR]

Reads only the parquet tables the studies wrote (``<studies>/<study>/jobs.parquet``,
``study.parquet``, ``metrics.parquet`` and the per-job ``steps.parquet`` they list); never
runs an experiment. Studies are found by their tables; each study's metadata
(``study.parquet``, from its experiment YAML) names the report section that draws it and
its baseline, rival and primary models; labels and colours come from the models' own
display blocks (in ``jobs.parquet``). A study whose section has no dedicated drawing gets
the generic summary section. Writes ``<out>/REPORT.md``, ``<out>/figures/*.png`` and
``<out>/flights.rrd`` (the frameworks' Fig. 5 flights side by side). When no table and no
report source changed since the last build into ``<out>`` (``<out>/.inputs.sha256``), the
report is kept as it is (``--force`` rebuilds).
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from reports import (ablation, calibration, cross_plant, figures, generalisation, motors,
                     online, physical, real_flights, rotational)
from reports.headline import baseline as _baseline, headlines, learned_cells
from reports.tables import (PAPER_TABLE1, Display, Study, baseline_cells, discover, display,
                            error_split, solve_times)
from reports.table1 import table1, table1_variants
from reports.summary import run_summary, summary_section
from reports.text import (DIFFERENCES, differences, facts, fmt, headline_section,
                          table1_protocol_rows, table1_rows)

# The sections of the paper's reproduction, in the report's order; a study names its own.
PAPER_SECTIONS = ("training", "open_loop_grid", "closed_loop_grid", "trajectories_3d",
                  "sample_complexity", physical.SECTION)
ABLATION = (ablation.SECTION, ablation.OPEN_SECTION)  # drawn by reports/ablation.py
GENERALISATION = (generalisation.SECTION, generalisation.OPEN_SECTION,  # reports/generalisation.py
                  generalisation.LOFO_SECTION)
DRAWN = (*PAPER_SECTIONS, *ABLATION, *GENERALISATION, online.SECTION,  # the rest: summaries
         rotational.SECTION, cross_plant.SECTION, calibration.SECTION, real_flights.SECTION,
         *motors.SECTIONS)
BUDGET_MS = 50.0  # ms per MPC step at 20 Hz: the real-time budget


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
        summarised = bool(st.meta.get("measures_divergence"))  # its own table counts them
        for metric, test, status, why in checks:
            sel = m[m["metric"] == metric]
            hits = sel[test(sel["value"].to_numpy(float))]
            if summarised and metric in ("diverged", "failed_solves") and len(hits):
                rows.append({"study": name, "job": f"{len(hits)} of {len(sel)} flights",
                             "status": status, "error": "measured: the study's section counts "
                             "them per cell (its flights are meant to reach the limits)"})
                continue
            for job in hits.itertuples():
                extra = f" ({int(job.value)} steps)" if metric == "failed_solves" else ""
                rows.append({"study": name, "job": job.job, "status": status,
                             "error": why + extra})
    return pd.DataFrame(rows, columns=["study", "job", "status", "error"])


def _fig5_flights(study: Study) -> dict[str, pd.DataFrame]:
    flights = {}
    if not study.ran:
        return flights
    ok = study.jobs[(study.jobs["status"] == "ok")].sort_values("seed")
    for model in study.models():
        sel = ok[ok["model"] == model]
        if len(sel):
            path = study.root / str(sel.iloc[0]["job"]) / "steps.parquet"
            if path.exists():
                flights[model] = pd.read_parquet(path)
    return flights


def write_recording(flights: dict[str, pd.DataFrame], path: Path, show: Display) -> Path:
    """The frameworks' flights side by side in one rerun recording."""
    import rerun as rr
    from matplotlib.colors import to_rgb

    rec = rr.RecordingStream(application_id="knode_bench_report", recording_id="fig5")
    rec.save(str(path))
    ref = next(iter(flights.values()))
    rec.log("world/reference", rr.LineStrips3D([ref[["ref_x", "ref_y", "ref_z"]].to_numpy()],
                                               colors=[[0, 0, 0]]), static=True)
    colours = {m: [int(round(255 * c)) for c in to_rgb(show.colour(m))]
               for m in flights if show.colour(m)}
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


def _absent(studies_dir: Path, study: str) -> str | None:
    """Why the pipeline's last run recorded ``study`` as missing (pipeline.parquet), or None."""
    path = Path(studies_dir) / "pipeline.parquet"
    if not path.exists():
        return None
    table = pd.read_parquet(path)
    row = table[(table["study"] == study) & (table["status"] == "missing")]
    return str(row["error"].iloc[0]) if len(row) and "error" in row else None


def _section(studies: dict[str, Study], section: str) -> Study:
    """The first study that draws ``section`` (an empty one when none ran)."""
    for st in studies.values():
        if st.section == section:
            return st
    return Study(section, pd.DataFrame(columns=["status", "model", "seed"]), pd.DataFrame(),
                 meta={"section": section})


def build(studies_dir: Path, out: Path) -> Path:
    """Write out/REPORT.md, out/figures/*.png, out/flights.rrd from studies_dir's tables."""
    studies = discover(studies_dir)
    show = display(list(studies.values()))
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    ol, cl = _section(studies, "open_loop_grid"), _section(studies, "closed_loop_grid")
    sample = _section(studies, "sample_complexity")
    heads = headlines(ol, cl, show)
    lines = ["# KNODE-MPC reproduction report", "",
             f"Built by `python -m reports.build` from the tables in `{studies_dir}` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; nothing here was typed "
             "in by hand: every number comes from a run listed in a study's `jobs.parquet`.",
             ""]
    commits = sorted({c for st in studies.values() if st.ran and "git_commit" in st.jobs
                      for c in st.jobs["git_commit"].dropna()})
    lines += run_summary(studies, commits, studies_dir, PAPER_SECTIONS)
    known = facts(cl, _baseline(cl), _section(studies, "training"), ol)
    lines += headline_section(heads, show, known["plant_drag"])
    lines += _table1(studies, sample, cl, fig_dir, show, known)
    lines += differences(heads, show, known, lambda m: _model_note(studies, m),
                         str(cl.meta.get("primary") or ol.meta.get("primary")))
    lines += ["", f"- **Training time (Table I)**: {DIFFERENCES['train_s'].format(**known)}", ""]
    lines += _breakdown(ol, cl, show)
    lines += _figures(ol, cl, _section(studies, "trajectories_3d"), fig_dir, show)
    trained = [st for st in studies.values() if st.section == "training"]
    lines += physical.section(_section(studies, physical.SECTION), fig_dir,
                              figures.physical_bars, show, trained)
    lines += calibration.section(_section(studies, physical.SECTION), show, trained,
                                 _section(studies, calibration.SECTION))
    if any(st.section in ABLATION for st in studies.values()):
        lines += ablation.section(_section(studies, ablation.OPEN_SECTION),
                                  _section(studies, ablation.SECTION), show)
    if any(st.section in GENERALISATION for st in studies.values()):
        lines += generalisation.section(_section(studies, generalisation.OPEN_SECTION),
                                        _section(studies, generalisation.SECTION), fig_dir,
                                        show, figures.heatmaps,
                                        _section(studies, generalisation.LOFO_SECTION),
                                        _section(studies, "training"),
                                        figures.coverage_histograms)
    lines += online.section(_section(studies, online.SECTION), fig_dir, show,
                            figures.event_errors)
    lines += rotational.section(_section(studies, rotational.SECTION), fig_dir, show,
                                figures.level_heatmap)
    lines += cross_plant.section(_section(studies, cross_plant.SECTION), show)
    lines += motors.section([_section(studies, s) for s in motors.SECTIONS], show, fig_dir,
                            figures.lag_curves)
    lines += real_flights.section(_section(studies, real_flights.SECTION), fig_dir, show,
                                  figures.horizon_curves,
                                  _absent(studies_dir, real_flights.SECTION))
    for st in studies.values():
        if st.section not in DRAWN:
            lines += summary_section(st, show)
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


def _table1(studies: dict[str, Study], sample: Study, cl: Study, fig_dir: Path,
            show: Display, known: dict[str, str]) -> list[str]:
    """Table I from the first sample-complexity study (its first variant), then every
    variant of every sample-complexity study side by side; ``known``: the facts its text
    quotes (reports.text.facts)."""
    if not sample.ran:
        return []
    variants = table1_variants(sample)
    t1 = table1(sample, cl, _baseline(cl), variant=variants[0] if variants else None)
    lines = ["", f"### {sample.meta.get('title') or 'Table I'}", ""]
    lines += table1_rows(t1)
    figures.sample_complexity_plot(t1, PAPER_TABLE1, fig_dir / "table1_sample_complexity.png")
    lines += ["", "![Table I](figures/table1_sample_complexity.png)", "",
              "How Table I is drawn: " + DIFFERENCES["table1"].format(**known),
              ""]
    runs = {}  # (model, draw, budget) -> the first study that ran it
    for st in studies.values():
        if st.section == sample.section and st.ran:
            for v in table1_variants(st):
                runs.setdefault(v, st)
    tables = [(st.name, v, table1(st, cl, _baseline(cl), variant=v)) for v, st in runs.items()]
    if len(tables) > 1:
        lines += ["Table I under every protocol run (DTW / nominal MPC's [%], median over "
                  "seeds; the same nominal MPC flights):", ""]
        lines += table1_protocol_rows(tables, show.mpc_label)
    return lines


def _model_note(studies: dict[str, Study], model: str) -> str:
    """A model's own explanation (its display block's note), as the job markers carry it."""
    for st in studies.values():
        if st.ran and "note" in st.jobs:
            notes = st.jobs.loc[st.jobs["model"] == model, "note"].dropna()
            if len(notes):
                return str(notes.iloc[0])
    return ""


def _breakdown(ol: Study, cl: Study, show: Display) -> list[str]:
    """Median normalised error per trajectory and per speed: where the models differ."""
    lines = []
    for title, study, norm, label in (("open loop", ol, False, show.label),
                                      ("closed loop", cl, True, show.mpc_label)):
        if not study.ran:
            continue
        cells = learned_cells(study, norm)
        df = pd.concat(cells.values(), ignore_index=True)
        df = df[df["status"] == "ok"]
        by = df.pivot_table(index="model", columns="speed", values="value", aggfunc="median")
        tr = df.pivot_table(index="model", columns="traj", values="value", aggfunc="median")
        lines += [f"Median DTW / nominal's, {title}, by speed [m/s] and by trajectory:", "",
                  "| model | " + " | ".join(f"{v:g}" for v in by.columns) + " | "
                  + " | ".join(tr.columns) + " |",
                  "|---" * (1 + len(by.columns) + len(tr.columns)) + "|"]
        for model in by.index:
            lines.append(f"| {label(model)} | "
                         + " | ".join(fmt(v, 3) for v in by.loc[model]) + " | "
                         + " | ".join(fmt(v, 3) for v in tr.loc[model]) + " |")
        lines.append("")
    return lines + _split_rows(cl, show)


def _split_rows(cl: Study, show: Display) -> list[str]:
    """Closed loop: each MPC's RMSE split along / across the reference's direction of travel
    (median over cells and seeds, by speed): drag shows up as along-track lag, which DTW
    warps away."""
    split = error_split(cl) if cl.ran else pd.DataFrame()
    if split.empty:
        return []
    speeds = sorted(split["speed"].unique())
    lines = ["Closed-loop RMSE [cm], along-track / cross-track (the error along and across the "
             "reference's direction of travel), median over cells and seeds, by speed [m/s]:",
             "", "| MPC | " + " | ".join(f"{v:g}" for v in speeds) + " |",
             "|---" * (1 + len(speeds)) + "|"]
    order = [m for m in cl.models() if m in set(split["model"])]
    for model in order:
        rows = split[split["model"] == model].set_index("speed")
        lines.append(f"| {show.mpc_label(model)} | " + " | ".join(
            f"{fmt(rows.loc[v, 'rmse_along'])} / {fmt(rows.loc[v, 'rmse_cross'])}"
            if v in rows.index else "n/a" for v in speeds) + " |")
    return lines + [""]


def _figures(ol: Study, cl: Study, fig5: Study, fig_dir: Path, show: Display) -> list[str]:
    lines = ["## Figures", ""]
    if ol.ran:
        cells = learned_cells(ol, False)
        figures.heatmaps(cells, "Open-loop prediction: DTW / nominal (Fig. 3)",
                         fig_dir / "fig3_open_loop.png", {m: show.label(m) for m in cells},
                         baseline_cells(ol, _baseline(ol)),
                         f"{show.label(_baseline(ol))}'s RMSE")
        lines += ["![Fig. 3](figures/fig3_open_loop.png)", ""]
    if cl.ran:
        cells = learned_cells(cl, True)
        figures.heatmaps(cells, "Closed-loop tracking: DTW / nominal MPC's (Fig. 4)",
                         fig_dir / "fig4_closed_loop.png", {m: show.mpc_label(m) for m in cells},
                         baseline_cells(cl, _baseline(cl)),
                         f"{show.mpc_label(_baseline(cl))}'s RMSE")
        lines += ["![Fig. 4](figures/fig4_closed_loop.png)", ""]
        times = solve_times(cl)
        if len(times):
            labels = {m: show.mpc_label(m) for m in cl.models()}
            figures.solve_time_plot(times, BUDGET_MS, fig_dir / "solve_times.png", labels)
            lines += ["### Solve time per MPC step across the closed-loop grid", "",
                      "Measured inside the sweep, two jobs at a time on the machine that ran "
                      "it (`make bench` times one flight on a quiet machine). The budget is "
                      f"the control period, {BUDGET_MS:g} ms at 20 Hz.", "",
                      "| framework | median [ms] | p99 [ms] | max [ms] | over budget |",
                      "|---|---|---|---|---|"]
            for model, df in times.groupby("model"):
                v = df["solve_time_ms"].to_numpy(float)
                lines.append(f"| {show.mpc_label(model)} | {np.median(v):.2f} | "
                             f"{np.percentile(v, 99):.2f} | {v.max():.2f} | "
                             f"{100 * np.mean(v > BUDGET_MS):.3f} % |")
            lines += ["", "![solve times](figures/solve_times.png)", ""]
    flights = _fig5_flights(fig5)
    if flights:
        first = fig5.jobs[fig5.jobs["status"] == "ok"].iloc[0]
        figures.trajectories_3d(flights, fig_dir / "fig5_trajectories.png",
                                {m: show.mpc_label(m) for m in flights},
                                {m: show.colour(m) for m in flights},
                                f"{str(first['traj']).capitalize()} r = {first['radius']:g} m at "
                                f"{first['speed']:g} m/s (seed {int(first['seed'])})")
        write_recording(flights, fig_dir.parent / "flights.rrd", show)
        lines += ["![Fig. 5](figures/fig5_trajectories.png)", "",
                  "Side by side in rerun: `rerun flights.rrd` (written next to this report).", ""]
    return lines


STAMP = ".inputs.sha256"  # in --out: what the last build was made from (not committed)


def inputs_key(studies_dir: Path) -> str:
    """sha256 of what a build reads: every parquet file under ``studies_dir`` (relative path,
    size, modification time; tables are written by atomic rename, so a rewrite changes the
    time) and the report's own sources."""
    digest = hashlib.sha256()
    for path in sorted(studies_dir.rglob("*.parquet")):
        st = path.stat()
        digest.update(f"{path.relative_to(studies_dir)}\0{st.st_size}\0{st.st_mtime_ns}\n"
                      .encode())
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--studies", type=Path, default=Path("outputs/studies"))
    parser.add_argument("--out", type=Path, default=Path("reports/paper"))
    parser.add_argument("--force", action="store_true",
                        help="build even if no table changed since the last build")
    args = parser.parse_args(argv)
    if not args.studies.is_dir():
        print(f"error: --studies={args.studies} is not a directory; run the studies first "
              "(make reproduce-paper)", file=sys.stderr)
        return 2
    key, stamp = inputs_key(args.studies), args.out / STAMP
    report = args.out / "REPORT.md"
    if (not args.force and report.exists() and stamp.exists()
            and stamp.read_text().strip() == key):
        print(f"report -> {report} (kept: no table under {args.studies} and no report source "
              "changed since it was built; --force rebuilds)")
        return 0
    report = build(args.studies, args.out)
    stamp.write_text(key + "\n")
    print(f"report -> {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
