"""Hydra callback: announce a sweep's size, and at its end gather its tables and summarise."""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

log = logging.getLogger("knode_bench.sweep")


class SweepSummary(Callback):
    """Writes sweep.json (study, job list) at the start; collect_study + a summary at the end.

    Job counts come from the job markers, not from in-process counters, so the summary is
    right under a parallel launcher (jobs run in worker processes).
    """

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from knode_bench.config.sweep import grid_jobs
        from knode_bench.records.markers import SWEEP_INFO, write_json_atomic

        jobs = grid_jobs(config.hydra.sweeper, list(config.hydra.overrides.task), resolve=True)
        self.start = time.time()
        sweep_dir = Path(config.hydra.sweep.dir)
        meta = config.get("meta")
        write_json_atomic(sweep_dir / SWEEP_INFO, {
            "study": config.get("study"), "task": config.get("task"),
            "meta": OmegaConf.to_container(meta, resolve=True) if meta is not None else {},
            "total": len(jobs), "jobs": jobs, "started": self.start})
        launcher = config.hydra.launcher.get("_target_", "?").rsplit(".", 1)[-1]
        log.info(f"sweep {config.get('study') or ''}: {len(jobs)} jobs with {launcher} "
                 f"-> {sweep_dir}")

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from knode_bench.records.studies import collect_study

        summary = collect_study(Path(config.hydra.sweep.dir))
        elapsed = time.time() - getattr(self, "start", time.time())
        log.info(f"sweep finished in {elapsed:.0f} s: {summary['jobs']} jobs, {summary['ok']} ok "
                 f"({summary['reused']} reused from an earlier run), {summary['failed']} "
                 f"failed, {summary['missing']} missing -> {config.hydra.sweep.dir}/jobs.parquet")
        for overrides, error in summary["failures"]:
            log.info(f"  not ok: {overrides}: {error}")
