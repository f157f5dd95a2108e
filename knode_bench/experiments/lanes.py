"""The pipeline's lanes (``--lanes N``): how many joblib workers each lane process gets, the
environment the lanes start in (workers and threads per process, the cores shared out), and
a lane's set-up. Split from :mod:`knode_bench.experiments.pipeline`, which launches them."""

from __future__ import annotations

import contextlib
import os
from typing import Optional

from hydra.core.plugins import Plugins
from hydra.core.utils import env_override


def lane_workers(lanes: int, cores: Optional[int] = None) -> int:
    """Joblib workers each of ``lanes`` lanes gets: the cores shared out, at least one."""
    from joblib import cpu_count

    return max(1, (cpu_count() if cores is None else cores) // max(1, lanes))


# what joblib sets for its loky workers (threads per worker: cores // workers); a lane with
# one worker runs its jobs in itself, so it needs the same limits, before its imports
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
               "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMBA_NUM_THREADS",
               "NUMEXPR_NUM_THREADS")


def lane_environment(lanes: int, workers: int) -> contextlib.AbstractContextManager:
    """The environment the lane processes start in (set on entry, inherited when they spawn;
    restored after, by Hydra's ``env_override`` as for a job's ``env_set``): joblib workers
    per lane (loky's ``LOKY_MAX_CPU_COUNT``) and, as joblib gives its workers, threads per
    process = the cores shared out among every worker."""
    from joblib import cpu_count

    threads = str(max(1, cpu_count() // max(1, lanes * workers)))
    values = {"LOKY_MAX_CPU_COUNT": str(workers)}
    values.update({v: os.environ.get(v) or threads for v in THREAD_VARS})  # a user's own wins
    return env_override(values)


def lane_init() -> None:
    """Set up a lane process: Hydra's plugins are scanned before the sweeper is imported."""
    Plugins.instance()
