"""Hydra's joblib launcher for grids of short jobs: the sweep's state shipped once per worker.

Hydra's joblib launcher sends, with every job, the Hydra context, the sweep config, the task
function and Hydra's singleton state (the config store with every schema). joblib pickles
each dispatch on its own, so a worker unpickles all of that again for every batch
(~0.15-0.3 s here) and rescans Hydra's plugins when it installs the state. Then Hydra's
``run_job`` deep-copies the job config twice, copies the ``hydra`` node three times and
writes the three ``.hydra`` files with PyYAML's pure-Python emitter. For a 1 s flight that
is a third of the job.

``BatchedJoblibLauncher`` (``hydra_plugins.knode_bench_launcher``, used by the grids through
``conf/hydra/launcher/joblib_batched.yaml``) keeps Hydra's launcher API and its job
semantics, and does the same work once where it can:

- the sweep's state is pickled once per launch; each dispatch carries those bytes and a
  token, and a worker unpickles them the first time it sees the token (its later batches
  reuse the objects, as the jobs of one joblib batch always did);
- each dispatch is a batch of jobs (``batch_size`` is a ceiling, lowered for a sweep too small
  to give every worker ``BATCHES_PER_WORKER`` batches, so no worker idles at the tail);
- each job is composed with the sweep's loader (``load_sweep_config``) and run by
  :func:`run_job`: Hydra's ``run_job`` step for step, with one deep copy (the task's config,
  without the ``hydra`` node it then deletes) instead of two, the ``hydra`` node installed
  once instead of three times, and the ``.hydra`` files written by libyaml's emitter
  (byte-equal to ``OmegaConf.to_yaml``, tested). The composition itself is the memo
  loader's (``config.loader``): a copy of the group choices' composition per job.

Results do not depend on the batch size or on the launcher (tests/experiments/test_launchers.py:
the same tables, and the same ``.hydra`` files, as Hydra's own joblib launcher).
"""

from __future__ import annotations

import copy
import logging
import math
import os
import pickle
import uuid
from pathlib import Path
from typing import Any, Optional, Sequence

import cloudpickle
from hydra.core.hydra_config import HydraConfig
from hydra.core.singleton import Singleton
from hydra.core.utils import (JobReturn, JobRuntime, JobStatus, _flush_loggers, configure_log,
                              env_override, filter_overrides, setup_globals)
from hydra import version
from hydra.types import HydraContext, TaskFunction
from hydra_plugins.hydra_joblib_launcher._core import process_joblib_cfg
from hydra_plugins.hydra_joblib_launcher.joblib_launcher import JoblibLauncher
from joblib import Parallel, delayed, effective_n_jobs
from omegaconf import DictConfig, OmegaConf, open_dict, read_write
from omegaconf.nodes import AnyNode

from knode_bench.records.provenance import yaml_text

log = logging.getLogger(__name__)
BATCHES_PER_WORKER = 4  # at least this many dispatches per worker before a batch grows
_STATE: dict[str, tuple] = {}  # this worker's unpickled sweep state, by launch token (one kept)


def balanced_batch_size(n_jobs: int, n_workers: int, batch_size: int) -> int:
    """The configured ``batch_size`` (jobs per dispatch), lowered so that each of
    ``n_workers`` gets at least ``BATCHES_PER_WORKER`` dispatches of ``n_jobs``; >= 1."""
    fair = math.floor(n_jobs / (max(1, n_workers) * BATCHES_PER_WORKER))
    return max(1, min(int(batch_size), fair))


def batches(jobs: Sequence[Any], size: int) -> list[list[Any]]:
    """``jobs`` in order, cut into consecutive lists of ``size`` (the last may be shorter)."""
    size = max(1, int(size))
    return [list(jobs[i:i + size]) for i in range(0, len(jobs), size)]


def _save(text: str, filename: str, output_dir: Path) -> None:
    output_dir.mkdir(parents=True, exist_ok=True)
    with open(output_dir / filename, "w", encoding="utf-8") as file:
        file.write(text)


def run_job(task_function: TaskFunction, config: DictConfig, job_dir_key: str,
            job_subdir_key: Optional[str], hydra_context: HydraContext) -> JobReturn:
    """``hydra.core.utils.run_job`` (Hydra 1.3) with less copying (module doc): the same
    output directory, ``.hydra`` files, logging, callbacks, working directory and JobReturn
    (its ``hydra_cfg`` is the read-only node HydraConfig holds for this job, not a copy)."""
    callbacks = hydra_context.callbacks
    old_cwd = os.getcwd()
    orig_hydra_cfg = HydraConfig.instance().cfg
    HydraConfig.instance().set_config(config)  # for the interpolations of the job's dirs
    output_dir = str(OmegaConf.select(config, job_dir_key))
    if job_subdir_key is not None:
        output_dir = os.path.join(output_dir, str(OmegaConf.select(config, job_subdir_key)))
    # Hydra sets it in the config and installs the hydra node again; setting it in both
    # gives the same node without a third copy of it
    for node in (config.hydra.runtime, HydraConfig.instance().cfg.hydra.runtime):
        with read_write(node), open_dict(node):
            node.output_dir = os.path.abspath(output_dir)
    chdir = False
    try:
        ret = JobReturn()
        task_cfg = _task_config(config)
        ret.cfg = task_cfg
        ret.hydra_cfg = HydraConfig.instance().cfg
        ret.overrides = OmegaConf.to_container(config.hydra.overrides.task)
        Path(output_dir).mkdir(parents=True, exist_ok=True)
        chdir = ret.hydra_cfg.hydra.job.chdir
        if chdir is None:  # Hydra's default: no chdir from version_base 1.2 on
            chdir = not version.base_at_least("1.2")
        if chdir:
            os.chdir(output_dir)
            ret.working_dir = output_dir
        else:
            ret.working_dir = os.getcwd()
        configure_log(config.hydra.job_logging, config.hydra.verbose)
        if config.hydra.output_subdir is not None:
            where = Path(config.hydra.runtime.output_dir) / Path(config.hydra.output_subdir)
            _save(yaml_text(task_cfg), "config.yaml", where)
            _save(yaml_text(ret.hydra_cfg), "hydra.yaml", where)
            _save(yaml_text(config.hydra.overrides.task), "overrides.yaml", where)
        with env_override(ret.hydra_cfg.hydra.job.env_set):
            callbacks.on_job_start(config=config, task_function=task_function)
            try:
                ret.return_value = task_function(task_cfg)
                ret.status = JobStatus.COMPLETED
            except Exception as e:  # noqa: BLE001 - Hydra's contract: the failure is returned
                ret.return_value = e
                ret.status = JobStatus.FAILED
        ret.task_name = JobRuntime.instance().get("name")
        _flush_loggers()
        callbacks.on_job_end(config=config, job_return=ret)
        return ret
    finally:
        HydraConfig.instance().cfg = orig_hydra_cfg
        if chdir:
            os.chdir(old_cwd)


def _task_config(config: DictConfig) -> DictConfig:
    """The job's config without its ``hydra`` node: Hydra's deep copy and delete, except
    that the ``hydra`` node (about half of the config) is not copied only to be deleted."""
    task_cfg = copy.deepcopy(config, {id(config._get_node("hydra")): AnyNode(None)})
    with read_write(task_cfg), open_dict(task_cfg):
        del task_cfg["hydra"]
    return task_cfg


def _state(token: str, blob: bytes) -> tuple:
    if token not in _STATE:
        _STATE.clear()
        # the sweep state this launch pickled (what Hydra's joblib launcher sends with every
        # job anyway); transport between the launching process and its workers, never a file
        _STATE[token] = pickle.loads(blob)
    return _STATE[token]


def execute_batch(token: str, blob: bytes, jobs: Sequence[tuple[int, Sequence[str]]]
                  ) -> list[JobReturn]:
    """Run (job index, overrides) pairs in this worker, as Hydra's joblib ``execute_job``
    does one by one, with the sweep's state unpickled once per worker (``token``)."""
    hydra_context, config, task_function, singleton_state = _state(token, blob)
    out = []
    for idx, overrides in jobs:
        setup_globals()
        Singleton.set_state(singleton_state)
        sweep_config = hydra_context.config_loader.load_sweep_config(config, list(overrides))
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = f"{sweep_config.hydra.job.name}_{idx}"
            sweep_config.hydra.job.num = idx
        out.append(run_job(task_function, sweep_config, "hydra.sweep.dir", "hydra.sweep.subdir",
                           hydra_context))
    return out


class BatchedJoblibLauncher(JoblibLauncher):
    """Hydra's ``JoblibLauncher`` for grids (module doc): an integer ``batch_size`` is a
    ceiling (:func:`balanced_batch_size`); ``"auto"`` gives joblib's own batching of
    Hydra's per-job dispatch."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.batch_ceiling = kwargs.get("batch_size", "auto")

    def launch(self, job_overrides: Sequence[Sequence[str]],
               initial_job_idx: int) -> Sequence[JobReturn]:
        if not str(self.batch_ceiling).isdigit():
            return super().launch(job_overrides, initial_job_idx)
        workers = effective_n_jobs(self.joblib.get("n_jobs"))
        size = balanced_batch_size(len(job_overrides), workers, int(self.batch_ceiling))
        self.joblib["batch_size"] = size  # what this launch used (logged)
        jobs = [(initial_job_idx + i, list(o)) for i, o in enumerate(job_overrides)]
        return [ret for batch in self.run_batches(batches(jobs, size)) for ret in batch]

    def run_batches(self, work: Sequence[Sequence[tuple[int, list[str]]]]
                    ) -> list[list[JobReturn]]:
        """Run batches of (job index, overrides) on the loky workers, in order."""
        assert self.config is not None and self.hydra_context is not None
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        joblib_cfg = {k: v for k, v in self.joblib.items() if k != "batch_size"}
        joblib_cfg["backend"] = "loky"  # as Hydra's: its threading backend cannot run Hydra
        process_joblib_cfg(joblib_cfg)
        log.info(f"Joblib.Parallel({', '.join(f'{k}={v}' for k, v in joblib_cfg.items())}) is "
                 f"launching {sum(map(len, work))} jobs in batches of {self.joblib['batch_size']}")
        log.info(f"Launching jobs, sweep output dir : {sweep_dir}")
        for batch in work:
            for idx, overrides in batch:
                log.info(f"\t#{idx} : {' '.join(filter_overrides(overrides))}")
        blob = cloudpickle.dumps((self.hydra_context, self.config, self.task_function,
                                  Singleton.get_state()))
        token = uuid.uuid4().hex
        return Parallel(**joblib_cfg, batch_size=1)(
            delayed(execute_batch)(token, blob, batch) for batch in work)
