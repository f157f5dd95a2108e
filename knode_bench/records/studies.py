"""Study tables: one sweep directory's job markers and metrics, gathered into parquet.

``collect_study(sweep_dir)`` writes, atomically, ``jobs.parquet`` (one row per expected
job: its status ``ok``/``failed``/``missing``, error, identity, whether it was reused from
an earlier run, its place in the sweep, and its model's display label and colour),
``study.parquet`` (one row: the study's metadata from its experiment config) and
``metrics.parquet`` (the long-form metrics of every ``ok`` job, with the
job's identity columns). Re-collecting after a re-run replaces both, so a killed and re-run
sweep has no duplicate rows. The report builder reads only these tables (and the job
directories' own parquet files that ``jobs.parquet`` points to).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Optional

import pandas as pd

from knode_bench.records.markers import MARKER, SWEEP_INFO, read_marker
from knode_bench.records.tables import write_parquet

JOB_COLUMNS = ("study", "job", "status", "error", "reused", "config_hash", "git_commit",
               "task", "model", "traj", "radius", "speed", "seed", "model_seed", "data_fraction", "subsample",
               "budget", "scenario", "event",
               "seconds", "overrides", "order", "label", "mpc_label", "colour", "note", "recipe",
               "differs", "protocol", "drag", "drag_params")
DISPLAY = ("label", "mpc_label", "colour", "note", "recipe", "differs")  # a model's display block
STUDY_COLUMNS = ("study", "task", "title", "scope", "section", "order", "baseline", "rival",
                 "primary", "training", "metric", "description",
                 "factorial",  # the gap analysis's second-stage levels (reports/ablation.py)
                 "pairs",  # (online, offline) models to compare (reports/online.py)
                 "reference",  # the physical analog's clean-data reference (reports/calibration.py)
                 "published",  # a peer's published table, as JSON (reports/real_flights.py)
                 "measures_divergence")  # its flights are meant to diverge (reports: one line)
IDENTITY = ("study", "job", "config_hash", "data_fraction", "subsample", "budget")


def _sweep_info(sweep_dir: Path) -> dict:
    try:
        return json.loads((sweep_dir / SWEEP_INFO).read_text())
    except (OSError, ValueError):
        return {}


_OVERRIDE_KEYS = {"model": str, "traj": str, "radius": float, "speed": float, "seed": int,
                  "model.data_fraction": float, "model.subsample": str, "model.budget": str,
                  "scenario": str, "event": str}


def _identity(overrides: list[str]) -> dict:
    """Grid coordinates of a job from its override list (for jobs that left no marker)."""
    ids = {}
    for item in overrides:
        key, _, value = item.lstrip("+").partition("=")
        if key in _OVERRIDE_KEYS:
            ids[key.replace("model.", "")] = _OVERRIDE_KEYS[key](value)
    return ids


def write_study_meta(sweep_dir: Path, meta: dict) -> None:
    """``study.parquet``: one row of the study's metadata (STUDY_COLUMNS; in no hash, so a
    study whose jobs are all reused still gets its experiment's current metadata); written
    only when it differs from the file there."""
    meta = {**meta, "published": json.dumps(meta["published"])
            if isinstance(meta.get("published"), (dict, list)) else meta.get("published")}
    row = pd.DataFrame([{c: meta.get(c) for c in STUDY_COLUMNS}],
                       columns=list(STUDY_COLUMNS)).astype(object)
    path = Path(sweep_dir) / "study.parquet"
    new = io.BytesIO()
    row.to_parquet(new, index=False, use_dictionary=False)  # as write_parquet writes it
    if path.exists() and path.read_bytes() == new.getvalue():
        return  # unchanged: the file and its time stamp (which the report's reuse reads) stay
    write_parquet(row, path)


def collect_study(sweep_dir: Path, started: Optional[float] = None) -> dict:
    """Gather sweep_dir/*/job.json and metrics into jobs.parquet and metrics.parquet."""
    sweep_dir = Path(sweep_dir)
    info = _sweep_info(sweep_dir)
    started = info.get("started", 0.0) if started is None else started
    order = {" ".join(job): k for k, job in enumerate(info.get("jobs", []))}
    rows, frames, seen = [], [], set()
    for marker_path in sorted(sweep_dir.glob(f"*/{MARKER}")):
        job_dir = marker_path.parent
        marker = read_marker(job_dir)
        if marker is None:
            continue
        row = {c: marker.get(c) for c in JOB_COLUMNS}
        display = marker.get("display") or {}
        row.update(job=job_dir.name, reused=marker_path.stat().st_mtime < started,
                   order=order.get(marker.get("overrides")),
                   **{k: display.get(k) for k in DISPLAY})
        rows.append(row)
        seen.add(marker.get("overrides"))
        metrics = job_dir / "metrics.parquet"
        if marker.get("status") == "ok" and metrics.exists():
            df = pd.read_parquet(metrics)
            df["job_model"] = marker.get("model")
            for c in IDENTITY:
                df[c] = row[c]
            frames.append(df)
    for overrides in info.get("jobs", []):
        text = " ".join(overrides)
        if text not in seen:
            rows.append({**{c: None for c in JOB_COLUMNS}, **_identity(overrides),
                         "study": info.get("study"), "status": "missing",
                         "error": "no result: the job never finished", "overrides": text,
                         "order": order[text]})
    jobs = pd.DataFrame(rows, columns=list(JOB_COLUMNS))
    write_parquet(jobs, sweep_dir / "jobs.parquet")
    write_study_meta(sweep_dir, {"study": info.get("study") or sweep_dir.name,
                                 "task": info.get("task"), **(info.get("meta") or {})})
    metrics = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    if len(metrics):  # a multi-step table has a row per flight and horizon of each metric
        per = ["traj", "horizon"] if "horizon" in metrics else []
        metrics = metrics.drop_duplicates(["job", "run_id", "model", *per, "metric"])
    write_parquet(metrics, sweep_dir / "metrics.parquet")
    counts = jobs["status"].value_counts().to_dict()
    return {"jobs": len(jobs), "ok": counts.get("ok", 0), "failed": counts.get("failed", 0),
            "missing": counts.get("missing", 0), "reused": int(jobs["reused"].fillna(False).sum()),
            "failures": jobs[jobs["status"] != "ok"][["overrides", "error"]].values.tolist()}
