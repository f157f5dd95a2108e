"""Report sections any study gets: the run summary and the generic per-cell summary."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from reports.tables import Display, Study
from reports.text import fmt


def run_summary(studies: dict[str, Study], commits: list[str], root: Path,
                sections: Sequence[str]) -> list[str]:
    """Jobs per study, the paper sections no study drew, the commits, the pipeline's times."""
    lines = ["| study | jobs | ok | failed | missing | compute [s] |", "|---|---|---|---|---|---|"]
    for name, st in studies.items():
        counts = st.jobs["status"].value_counts()
        lines.append(f"| {name} | {len(st.jobs)} | {counts.get('ok', 0)} | "
                     f"{counts.get('failed', 0)} | {counts.get('missing', 0)} | "
                     f"{st.jobs['seconds'].fillna(0).sum():.0f} |")
    for section in sections:
        if not any(st.section == section for st in studies.values()):
            lines.append(f"| {section} | not run | | | | |")
    shown = [f"`{c[:12]}{'-dirty' if c.endswith('-dirty') else ''}`" for c in commits]
    lines += ["", f"Code: commit(s) {', '.join(shown) or 'unknown'} (from the job markers).",
              ""]
    timing = Path(root) / "pipeline.parquet"
    if timing.exists():
        t = pd.read_parquet(timing)
        lines += ["Wall-clock time of the last pipeline run (`make reproduce-*`), per study, on "
                  "the machine that ran it:", "", "| study | scope | status | wall [s] |",
                  "|---|---|---|---|"]
        lines += [f"| {r.study} | {r.scope} | {r.status} | {r.seconds:.0f} |"
                  for r in t.itertuples()]
        lines += [f"| total | | | {covered_seconds(t):.0f} |", ""]
        lanes = t["lanes"].dropna() if "lanes" in t else pd.Series(dtype=float)
        if (lanes > 1).any():
            lines += [f"Studies ran up to {int(lanes.max())} at a time (`--lanes`), the cores "
                      "shared out among them: a study's wall time overlaps others', and the "
                      "total counts the time any study ran once.", ""]
    return lines


def covered_seconds(timing: pd.DataFrame) -> float:
    """Wall-clock seconds in which at least one study ran: the union of the intervals
    [finished - seconds, finished] of the timing table's rows (their sum when studies ran
    one after another; overlaps counted once when they ran side by side)."""
    spans = sorted((f - s, f) for s, f in zip(timing["seconds"], timing["finished"])
                   if np.isfinite(s) and np.isfinite(f))
    total, end = 0.0, -np.inf
    for lo, hi in spans:
        if hi > end:
            total += hi - max(lo, end)
            end = hi
    return total


def summary_section(study: Study, show: Display) -> list[str]:
    """Any study without a dedicated drawing: per model and grid cell, the median over
    seeds of the study's metric (meta.metric, default dtw_3d), and its ratio to the
    baseline's in the same cell when the study names a baseline."""
    title = study.meta.get("title") or study.name
    lines = [f"## {title}", "", f"Study `{study.name}` ({study.meta.get('scope') or 'unscoped'}"
             f"): {study.meta.get('description') or ''}".rstrip(": "), ""]
    m = study.metrics
    metric = str(study.meta.get("metric") or "dtw_3d")
    if not study.ran or m.empty or metric not in set(m["metric"]):
        return lines + [f"No `{metric}` results.", ""]
    sel = m[(m["metric"] == metric) & (m["model"] == m["job_model"])]
    cell = [c for c in ("traj", "radius", "speed", "scenario") if c in sel and sel[c].notna().any()]
    med = sel.groupby(["job_model", *cell])["value"].median()
    base = study.meta.get("baseline")
    models = [x for x in study.models() if x in set(sel["job_model"])]
    lines += ["| model | " + " | ".join(cell) + f" | {metric} (median over seeds) |"
              + (f" / {show.mpc_label(base)}'s |" if base else ""),
              "|---" * (len(cell) + 2 + bool(base)) + "|"]
    for model in models:
        for key, value in med.loc[model].items():
            key = key if isinstance(key, tuple) else (key,)
            row = f"| {show.mpc_label(model)} | " + " | ".join(f"{k:g}" if isinstance(k, float)
                                                               else str(k) for k in key)
            row += f" | {fmt(value, 4)} |"
            if base:
                ref = med.get((base, *key), np.nan)
                row += f" {fmt(value / ref, 3)} |"
            lines.append(row)
    return lines + [""]
