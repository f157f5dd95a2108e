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
