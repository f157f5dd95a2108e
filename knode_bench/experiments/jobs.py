"""Sweep jobs that skip what is done, survive what fails and say where they are.

Every task body runs through :func:`run_job`. A job's directory (Hydra's run or sweep-job
directory) holds its result files and, written last and atomically, ``job.json``: the
content hash of the job's resolved config, its status (``ok`` or ``failed``, with the
error) and its identity (study, model, trajectory, radius, speed, seed). Re-running a sweep
skips each job whose marker says ``ok`` for the same config hash and redoes the others; a
job killed mid-way has no marker and is redone. A job that raises inside a multirun is
recorded as failed and the sweep goes on; a single run re-raises after recording.
"""

from __future__ import annotations

import json
import logging
import os
import time
import traceback
from pathlib import Path
from typing import Any, Callable

from omegaconf import DictConfig, OmegaConf

from knode_bench.config.resolved import frozen_job
from knode_bench.experiments.common import output_dir, prepare
from knode_bench.records.markers import MARKER, SWEEP_INFO, read_marker, write_json_atomic
from knode_bench.records.provenance import config_hash, git_commit
from knode_bench.training.build import FRACTION_KEYS

log = logging.getLogger("knode_bench.jobs")

RESULT_FILES = ("metrics.parquet", "steps.parquet", "history.parquet", "coverage.parquet",
                "updates.parquet",
                "run.rrd", "model.npz", "model.json", "config.yaml", "provenance.json")
job_hash = config_hash  # the job's identity is its config's content hash (records.provenance)


def _hydra() -> Any:
    from hydra.core.hydra_config import HydraConfig

    return HydraConfig.get() if HydraConfig.initialized() else None


def _container(node: Any) -> Any:
    return OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node


def _drag_params(drag: Any) -> str:
    """The drag node's sizes as JSON (no ``_target_``), or "" for a task without one."""
    if not isinstance(drag, DictConfig):
        return ""
    return json.dumps({k: v for k, v in _container(drag).items() if not k.startswith("_")},
                      sort_keys=True)


def _model_seed(cfg: DictConfig, model) -> int:
    if model is None or model.get("seed") is None:
        return -1
    return int(model.get("seed"))


def job_identity(cfg: DictConfig) -> dict:
    """Study, component choices and grid coordinates of a job (no instantiation needed)."""
    hc = _hydra()
    choices = dict(hc.runtime.choices) if hc is not None else {}
    model = cfg.get("model")
    ids = {
        "study": cfg.get("study") or "",
        "task": str(cfg.task),
        "model": choices.get("model") or (model.get("name") if model is not None else "") or "",
        "traj": choices.get("traj") or "",
        "radius": float(cfg.get("radius", float("nan"))),
        "speed": float(cfg.get("speed", float("nan"))),
        "seed": int(cfg.seed),
        # the learned model's training seed (model.seed: the run's seed, or in the cascade
        # its model_seed); -1 for a job without a learned model
        "model_seed": _model_seed(cfg, model),
        "data_fraction": float(model.get("data_fraction", 1.0)) if model is not None else 1.0,
        # how a fraction < 1 is drawn and trained (Table I); "" for models without one
        **{k: str(model.get(k) or "") if model is not None else "" for k in FRACTION_KEYS},
        "scenario": cfg.get("scenario") or "",
        "event": choices.get("event") or "",  # an in-flight change of the plant (#16)
        "display": _container(model.get("display")) if model is not None else None,
        # the simulated plant's protocol and drag (choice names, and the sizes it flew)
        "protocol": choices.get("protocol") or "",
        "drag": choices.get("drag") or "",
        "drag_params": _drag_params(cfg.get("drag")),
    }
    if hc is not None:
        ids["overrides"] = " ".join(hc.overrides.task)
    return ids


def _source_key() -> str | None:
    """The key the skipping sweeper compares before launch (None outside Hydra)."""
    hc = _hydra()
    if hc is None:
        return None
    from knode_bench.experiments.sweeper import source_key

    return source_key(str(hc.job.config_name), list(hc.overrides.task),
                      [str(s) for s in hc.searchpath])


def _refresh_source_key(job_dir: Path, marker: dict) -> None:
    """A job skipped on its full config hash records today's source key and overrides (a
    study moved to another study_root has other overrides), so that the next sweep leaves it
    out before launch; the marker keeps its time (it still counts as reused)."""
    key, hc = _source_key(), _hydra()
    overrides = " ".join(hc.overrides.task) if hc is not None else marker.get("overrides")
    if key is None or (marker.get("source_key") == key and marker.get("overrides") == overrides):
        return
    path = job_dir / MARKER
    stat = path.stat()
    write_json_atomic(path, {**marker, "source_key": key, "overrides": overrides})
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))


def _progress_prefix() -> str:
    """'[study k/N]' inside a multirun (N from the sweep's sweep.json), else ''."""
    if not in_multirun():
        return ""
    hc = _hydra()
    try:
        info = json.loads((Path(hc.sweep.dir) / SWEEP_INFO).read_text())
        return f"[{info.get('study') or 'sweep'} job {hc.job.num + 1}/{info['total']}] "
    except (OSError, ValueError, KeyError):
        return f"[job {hc.job.num + 1}] "


def in_multirun() -> bool:
    hc = _hydra()
    return hc is not None and hc.mode is not None and hc.mode.name == "MULTIRUN"


def _clear(job_dir: Path) -> None:
    """Remove the marker first, then old result files: a half-redone job never looks done;
    and the temporary files of atomic writes that a killed run left behind."""
    for name in (MARKER,) + RESULT_FILES:
        path = job_dir / name
        if path.exists():
            path.unlink()
    for stale in job_dir.glob(".*.tmp"):
        stale.unlink(missing_ok=True)


def run_job(cfg: DictConfig, body: Callable[[DictConfig], dict],
            skip_done: bool = True) -> dict:
    """Run body(cfg) under the skip/record protocol; returns body's dict plus 'status'.
    The config is read-only meanwhile, and resolved once (``config.resolved``)."""
    with frozen_job(cfg):
        return _run_job(cfg, body, skip_done)


def _run_job(cfg: DictConfig, body: Callable[[DictConfig], dict], skip_done: bool) -> dict:
    prepare(cfg)
    out = output_dir(cfg)
    key = job_hash(cfg)
    prefix = _progress_prefix()
    marker = read_marker(out)
    if skip_done and marker and marker.get("status") == "ok" and marker.get("config_hash") == key:
        log.info(f"{prefix}skipped: results for config {key} already in {out}")
        _refresh_source_key(out, marker)
        return {"out_dir": out, "status": "skipped", "config_hash": key}
    out.mkdir(parents=True, exist_ok=True)
    _clear(out)
    record = {"config_hash": key, **job_identity(cfg), "git_commit": git_commit(),
              "source_key": _source_key()}
    start = time.perf_counter()
    try:
        result = body(cfg)
    except Exception as exc:
        lines = [ln.strip() for ln in f"{type(exc).__name__}: {exc}".splitlines() if ln.strip()]
        record.update(status="failed", error=" ".join(lines[:3])[:300],
                      traceback=traceback.format_exc(limit=8),
                      seconds=time.perf_counter() - start)
        write_json_atomic(out / MARKER, record)
        if not in_multirun():
            raise
        log.error(f"{prefix}FAILED ({record['error']}); recorded in {out / MARKER}, "
                  "the sweep goes on")
        return {"out_dir": out, "status": "failed", "config_hash": key,
                "error": record["error"]}
    record.update(status="ok", error=None, seconds=time.perf_counter() - start)
    write_json_atomic(out / MARKER, record)
    log.info(f"{prefix}done in {record['seconds']:.1f} s -> {out}")
    return {**result, "status": "ok", "config_hash": key}
