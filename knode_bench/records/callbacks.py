"""Hydra callback: a one-line summary per sweep job and a closing summary of the sweep."""

from __future__ import annotations

import logging
import time
from typing import Any

from hydra.core.utils import JobReturn, JobStatus
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

log = logging.getLogger("knode_bench.sweep")


class SweepSummary(Callback):
    """Counts finished and failed jobs of a multirun and logs a summary at its end."""

    def __init__(self) -> None:
        self.done = 0
        self.failed: list[str] = []
        self.start = time.perf_counter()

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self.done, self.failed, self.start = 0, [], time.perf_counter()

    def on_job_end(self, config: DictConfig, job_return: JobReturn, **kwargs: Any) -> None:
        self.done += 1
        if job_return.status != JobStatus.COMPLETED:
            self.failed.append(" ".join(job_return.overrides or []))

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        elapsed = time.perf_counter() - self.start
        log.info(f"sweep finished: {self.done} jobs, {len(self.failed)} failed, "
                 f"{elapsed:.1f} s -> {config.hydra.sweep.dir}")
        for overrides in self.failed:
            log.info(f"  failed: {overrides}")
