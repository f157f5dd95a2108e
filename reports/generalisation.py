"""Generalisation: where each model may be trusted, per trajectory family and drag.

Reads the two generalisation studies' tables (closed loop: ``section: generalisation``;
open loop: ``generalisation_open_loop``); a job's drag is its ``drag=<option>`` override.
Per loop, drag, model and family: the share of the family's cells (radius x speed) in which
the model beats nominal (its median over seeds of DTW / nominal's below 1) with a two-stage
bootstrap interval (reports/stats.py), the medians of DTW and RMSE over nominal's, and the
median share of the flight outside the model's training data (``out_of_envelope``:
interpolation 0, extrapolation 1). A heat map per loop and drag shows every cell.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from reports import coverage, stats
from reports.headline import baseline, learned_cells
from reports.tables import Display, Study, baseline_cells, override_values, where_override
from reports.text import fmt, plant_drag

SECTION = "generalisation"
OPEN_SECTION = "generalisation_open_loop"
LOFO_SECTION = "generalisation_lofo"  # leave one family out (conf/experiment/generalisation_lofo)
TARGET = 0.5  # closed-loop median DTW and RMSE / nominal's at most this on every family
PLANAR = ("circle", "lemniscate")  # the paper's families: the training data's plane


def families(study: Study) -> list[str]:
    """The trajectory families a study flew, the paper's first."""
    found = list(dict.fromkeys(study.jobs["traj"].dropna())) if study.ran else []
    return sorted(found, key=lambda f: (f not in PLANAR, found.index(f)))


def _envelope(study: Study, model: str, family: str) -> float:
    m = study.metrics
    if m.empty:
        return float("nan")
    sel = m[(m["metric"] == "out_of_envelope") & (m["model"] == model)
            & (m["job_model"] == model) & (m["traj"] == family)]
    return float(sel["value"].median()) if len(sel) else float("nan")


def _median(values: pd.Series) -> float:
    """The median of the finite values (nan when there are none)."""
    return float(np.nanmedian(values)) if len(values) else float("nan")


def _pair(dtw: pd.Series, rmse: pd.Series) -> str:
    """'median DTW / median RMSE' of a set of cells' ratios to nominal's."""
    return f"{fmt(_median(dtw), 2)} / {fmt(_median(rmse), 2)}"


def trust(study: Study, normalise: bool,
          dtw: dict[str, pd.DataFrame] | None = None) -> pd.DataFrame:
    """One row per (model, family): share (Estimate of the cells beating nominal in DTW),
    dtw and rmse (medians over cells of the seeds' medians of the ratios to nominal's),
    envelope (median out_of_envelope), cells. ``dtw``: the study's learned_cells of DTW,
    when the caller has them."""
    dtw = learned_cells(study, normalise, metric="dtw_3d") if dtw is None else dtw
    rmse = learned_cells(study, normalise, metric="rmse")
    rows = []
    for model, cells in dtw.items():
        for family in families(study):
            mine = cells[cells["traj"] == family]
            theirs = rmse.get(model, pd.DataFrame(columns=["traj", "value"]))
            theirs = theirs[theirs["traj"] == family]
            rows.append({"model": model, "family": family,
                         "share": stats.share_below(list(mine["values"])),
                         "dtw": _median(mine["value"]), "rmse": _median(theirs["value"]),
                         "envelope": _envelope(study, model, family), "cells": len(mine)})
    return pd.DataFrame(rows)


def _cell(row) -> str:
    e = row.share
    share = f"{fmt(e.value, 0)} % [{fmt(e.lo, 0)}, {fmt(e.hi, 0)}]" if e.finite else "n/a"
    return f"{share} · {fmt(row.dtw, 2)} / {fmt(row.rmse, 2)} · {fmt(row.envelope, 2)}"


def verdict(table: pd.DataFrame, model: str) -> str:
    """Whether a model's median DTW and RMSE / nominal's are <= TARGET on every family."""
    mine = table[table["model"] == model]
    missed = [r.family for r in mine.itertuples()
              if not (r.dtw <= TARGET and r.rmse <= TARGET)]
    if mine.empty:
        return "no runs"
    return (f"<= {TARGET:g} in DTW and RMSE on every family" if not missed
            else f"above {TARGET:g} (DTW or RMSE) on {', '.join(missed)}")


def speed_rows(study: Study, normalise: bool, dtw: dict[str, pd.DataFrame],
               show: Display) -> list[str]:
    """Markdown rows: per model, the median over cells (families x radii) of the seeds'
    medians of DTW and RMSE over nominal's, per speed."""
    rmse = learned_cells(study, normalise, metric="rmse")
    speeds = sorted({float(v) for cells in dtw.values() for v in cells["speed"]})
    lines = ["| model | " + " | ".join(f"{v:g}" for v in speeds) + " |",
             "|---" * (len(speeds) + 1) + "|"]
    for model, cells in dtw.items():
        theirs = rmse.get(model, pd.DataFrame(columns=["speed", "value"]))
        row = []
        for v in speeds:
            a = cells[cells["speed"] == v]["value"]
            b = theirs[theirs["speed"] == v]["value"]
            row.append(_pair(a, b))
        label = show.mpc_label(model) if normalise else show.label(model)
        lines.append(f"| {label} | " + " | ".join(row) + " |")
    return lines


def lofo_rows(study: Study, show: Display) -> list[str]:
    """Markdown: per family, each model's median DTW / RMSE over nominal's, and the
    improvement [95 % CI] of having seen the family (``rival``, e.g. knode_shapes, over
    ``primary``, knode_lofo, which did not) and of the other families' flights
    (``primary`` over the envelope-only model, the study's remaining one)."""
    dtw = learned_cells(study, True)
    rmse = learned_cells(study, True, metric="rmse")
    seen, unseen = str(study.meta.get("rival")), str(study.meta.get("primary"))
    plain = [m for m in dtw if m not in (seen, unseen)]
    if seen not in dtw or unseen not in dtw:
        return ["Not every model of the study ran.", ""]
    models = [*plain, unseen, seen]
    lines = ["| family | " + " | ".join(show.mpc_label(m) for m in models)
             + f" | seeing the family: {show.mpc_label(seen)} vs {show.mpc_label(unseen)} "
             + "".join(f"| other families' flights: {show.mpc_label(unseen)} vs "
                       f"{show.mpc_label(m)} " for m in plain) + "|",
             "|---" * (len(models) + 2 + len(plain)) + "|"]

    def values(model: str, family: str) -> list:
        cells = dtw[model]
        return list(cells[cells["traj"] == family]["values"])

    for family in families(study):
        row = []
        for m in models:
            a = dtw[m][dtw[m]["traj"] == family]["value"]
            b = rmse.get(m, pd.DataFrame(columns=["traj", "value"]))
            b = b[b["traj"] == family]["value"]
            row.append(_pair(a, b))
        gains = [stats.improvement(values(seen, family), values(unseen, family))]
        gains += [stats.improvement(values(unseen, family), values(m, family)) for m in plain]
        row += [f"{fmt(e.value)} % [{fmt(e.lo)}, {fmt(e.hi)}]" if e.finite else "n/a"
                for e in gains]
        lines.append(f"| {family} | " + " | ".join(row) + " |")
    return lines + [""]


def lofo_section(study: Study, show: Display) -> list[str]:
    """The leave-one-family-out part of the generalisation section ([] when not run)."""
    if not study.ran:
        return []
    seeds = sorted({int(s) for s in study.jobs["seed"].dropna()})
    seen, unseen = study.meta.get("rival"), study.meta.get("primary")
    lines = ["### Leave one family out (closed loop)", "",
             f"`{study.name}`: {show.mpc_label(str(unseen))} (`model={unseen}`) is trained "
             "on the envelope data plus one flight along every family but the one it flies; "
             f"{show.mpc_label(str(seen))} (`model={seen}`) saw all six; both fly the "
             f"generalisation cells. Plant: {plant_drag(study)}. Seeds: "
             f"{', '.join(map(str, seeds))}"
             + (" (one: the intervals are over cells only)" if len(seeds) == 1 else "")
             + ". Cells: median DTW / RMSE over nominal's; improvements in DTW [95 % CI, "
             "two-stage bootstrap; positive: the first model is better].", ""]
    return lines + lofo_rows(study, show)


def _one(study: Study, loop: str, normalise: bool, fig_dir: Path, show: Display,
         heatmaps: Callable) -> list[str]:
    lines = []
    for drag in override_values(study, "drag") or [""]:
        sub = where_override(study, "drag", drag) if drag else study
        values = learned_cells(sub, normalise)  # DTW / nominal's per model and cell
        table = trust(sub, normalise, values)
        if table.empty:
            continue
        fams = families(sub)
        lines += [f"### {loop}, `drag={drag or 'as run'}`", "",
                  f"Plant: {plant_drag(sub)}.", "",
                  "| model | " + " | ".join(f"{f}" + ("" if f in PLANAR else " (3-D)")
                                          for f in fams) + " | verdict |",
                  "|---" * (len(fams) + 2) + "|"]
        for model in dict.fromkeys(table["model"]):
            mine = table[table["model"] == model].set_index("family")
            lines.append(f"| {show.mpc_label(model) if normalise else show.label(model)} | "
                         + " | ".join(_cell(mine.loc[f]) if f in mine.index else "no runs"
                                      for f in fams) + f" | {verdict(table, model)} |")
        lines += ["", "By speed [m/s], all families and radii: median DTW / RMSE over nominal's "
                  "(every speed column):", ""]
        lines += speed_rows(sub, normalise, values, show)
        name = f"generalisation_{'closed' if normalise else 'open'}_{drag or 'run'}.png"
        reference = baseline_cells(sub, baseline(sub)) if normalise else None
        labels = {m: (show.mpc_label(m) if normalise else show.label(m)) for m in values}
        heatmaps(values, f"{loop}, drag={drag}: DTW / nominal's", fig_dir / name, labels,
                 reference, "nominal MPC's RMSE" if normalise else "")
        lines += ["", f"![{loop}, {drag}](figures/{name})", ""]
    return lines


def section(open_study: Study, closed: Study, fig_dir: Path, show: Display,
            heatmaps: Callable, lofo: Study | None = None, train: Study | None = None,
            coverage_plot: Callable | None = None) -> list[str]:
    """Markdown: per loop and drag, the 'where to trust each model' table, its by-speed
    table and its heat map (``heatmaps``: reports.figures.heatmaps); then the
    leave-one-family-out table (``lofo``) and the training data's coverage against the
    closed-loop study's flights (``train``'s models; ``coverage_plot``:
    reports.figures.coverage_histograms)."""
    title = "## Generalisation: where each model may be trusted"
    if not closed.ran and not open_study.ran:
        return [title, "", "Not run (`make reproduce-all` runs generalisation and "
                "generalisation_open_loop).", ""]
    lines = [title, "", "Every model on every trajectory family (3-D: with vertical motion, "
             "conf/traj/), r x speed cells, 3 seeds; the learned models are the grids' "
             "(each trained on the data spec its YAML names: the recommended KNODE on "
             "`data=envelope`, random 3-D paths that follow no evaluation family; the "
             "paper's recipe and its GP on the paper's planar circles). Cell: the share of the "
             "family's cells in which the model beats nominal (its median over seeds of DTW "
             "/ nominal's below 1) [95 % CI, two-stage bootstrap] · median DTW / RMSE over "
             "nominal's · median share of the flight outside the model's training data "
             f"(out_of_envelope: 0 interpolation, 1 extrapolation). Verdict: the generalisation target, "
             f"median DTW and RMSE / nominal's <= {TARGET:g} on every family.", ""]
    if closed.ran:
        lines += _one(closed, "Closed loop", True, fig_dir, show, heatmaps)
    if open_study.ran:
        lines += _one(open_study, "Open loop", False, fig_dir, show, heatmaps)
    if lofo is not None:
        lines += lofo_section(lofo, show)
    if train is not None and coverage_plot is not None:
        lines += coverage.section(train, closed, fig_dir, show, coverage_plot)
    return lines

