"""Hydra's joblib launcher with a batch size that suits the sweep it is given.

Every joblib dispatch pickles the Hydra context, the sweep config and Hydra's singleton
state (~0.1 s to write, ~0.15 s to read), so grids of short jobs ship several jobs per
dispatch (``batch_size`` in ``conf/hydra/launcher/joblib_batched.yaml``). A fixed batch
size starves a worker on a small sweep: 6 jobs in batches of 4 give one worker 4 jobs and
the other 2 (the quick physical analog's one worker sat idle for most of that sweep).
``BatchedJoblibLauncher`` (``hydra_plugins.knode_bench_launcher``) lowers the batch for a
sweep too small to give every worker several batches; results do not depend on it.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from hydra.core.utils import JobReturn
from hydra_plugins.hydra_joblib_launcher.joblib_launcher import JoblibLauncher
from joblib import effective_n_jobs

BATCHES_PER_WORKER = 4  # at least this many dispatches per worker before a batch grows


def balanced_batch_size(n_jobs: int, n_workers: int, batch_size: int) -> int:
    """The configured ``batch_size`` (jobs per dispatch), lowered so that each of
    ``n_workers`` gets at least ``BATCHES_PER_WORKER`` dispatches of ``n_jobs``; >= 1."""
    fair = math.floor(n_jobs / (max(1, n_workers) * BATCHES_PER_WORKER))
    return max(1, min(int(batch_size), fair))


class BatchedJoblibLauncher(JoblibLauncher):
    """Hydra's ``JoblibLauncher`` whose integer ``batch_size`` is a ceiling: each launch
    uses :func:`balanced_batch_size` of its own number of jobs (``"auto"`` is left to joblib)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.batch_ceiling = kwargs.get("batch_size", "auto")

    def launch(self, job_overrides: Sequence[Sequence[str]],
               initial_job_idx: int) -> Sequence[JobReturn]:
        if str(self.batch_ceiling).isdigit():
            workers = effective_n_jobs(self.joblib.get("n_jobs"))
            self.joblib["batch_size"] = balanced_batch_size(len(job_overrides), workers,
                                                            int(self.batch_ceiling))
        return super().launch(job_overrides, initial_job_idx)
