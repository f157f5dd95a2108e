"""The same sweep on joblib, submitit (the code path SLURM uses) and Ray gives identical
tables: metrics.parquet equal but for timing metrics, every model trained afresh per launcher."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.integration
TIMING = {"solve_ms_median", "solve_ms_p99", "solve_ms_max", "realtime_factor", "train_seconds"}
GRID = ["+experiment=fig5_trajectories", "model=gp", "seed=0", "radius=4,5",
        "duration=1.0", "rrd=false", "model.data.duration=1.5"]
LAUNCHERS = {
    "joblib": ["hydra/launcher=joblib_batched", "hydra.launcher.n_jobs=2"],  # as the grids
    "submitit_local": ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10"],
    "ray": ["hydra/launcher=ray", "+hydra.launcher.ray.init.num_cpus=2",
            "+hydra.launcher.ray.init.include_dashboard=false"],
}


def sweep(tmp: Path, launcher: str) -> pd.DataFrame:
    root = tmp / launcher
    env = {**os.environ, "KNODE_BENCH_CACHE": str(root / "cache"),
           "RAY_USAGE_STATS_ENABLED": "0"}
    proc = subprocess.run([sys.executable, "-m", "tasks.closed_loop", "-m", *GRID,
                           f"study_root={root}", *LAUNCHERS[launcher]], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = pd.read_parquet(root / "fig5_trajectories" / "jobs.parquet")
    assert len(jobs) == 2 and (jobs["status"] == "ok").all()
    m = pd.read_parquet(root / "fig5_trajectories" / "metrics.parquet")
    m = m[~m["metric"].isin(TIMING)]
    return m.sort_values(["job", "metric"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> pd.DataFrame:
    return sweep(tmp_path_factory.mktemp("launchers"), "joblib")


@pytest.mark.parametrize("launcher", [
    "submitit_local", pytest.param("ray", marks=pytest.mark.slow)])
def test_identical_tables_on_every_launcher(launcher, reference, tmp_path):
    pytest.importorskip({"submitit_local": "hydra_plugins.hydra_submitit_launcher",
                         "ray": "hydra_plugins.hydra_ray_launcher"}[launcher])
    pd.testing.assert_frame_equal(sweep(tmp_path, launcher), reference)


@pytest.mark.unit
def test_batched_launcher_gives_every_worker_several_batches():
    """The batch size is a ceiling: a small sweep is not split 4 + 2 over two workers."""
    from knode_bench.experiments.launcher import BatchedJoblibLauncher, balanced_batch_size

    assert balanced_batch_size(432, 2, 4) == 4  # a paper grid: the configured batch
    assert balanced_batch_size(16, 2, 4) == 2
    assert balanced_batch_size(6, 2, 4) == 1 and balanced_batch_size(0, 2, 4) == 1
    launched = []

    class Probe(BatchedJoblibLauncher):
        def launch(self, job_overrides, initial_job_idx):
            with pytest.MonkeyPatch.context() as mp:  # record what joblib would be given
                mp.setattr("hydra_plugins.hydra_joblib_launcher._core.launch",
                           lambda launcher, job_overrides, initial_job_idx:
                           launched.append(dict(launcher.joblib)) or [])
                return super().launch(job_overrides, initial_job_idx)

    probe = Probe(n_jobs=2, batch_size=4)
    for n in (6, 432, 6):
        probe.launch([["seed=0"]] * n, 0)
    assert [c["batch_size"] for c in launched] == [1, 4, 1]
    assert Probe(n_jobs=2, batch_size="auto").launch([["seed=0"]] * 6, 0) == [] \
        and launched[-1]["batch_size"] == "auto"


@pytest.mark.unit
def test_the_grids_launcher_is_the_batched_one():
    from hydra import compose, initialize_config_dir

    from knode_bench.config.schema import register_configs
    from tests.conftest import CONF

    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("closed_loop", ["+experiment=closed_loop_grid"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_ == "hydra_plugins.knode_bench_launcher.BatchedJoblibLauncher"
