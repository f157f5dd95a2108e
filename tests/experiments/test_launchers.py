"""The same sweep on joblib, submitit (the code path SLURM uses) and Ray gives identical
tables: metrics.parquet equal but for timing metrics, every model trained afresh per launcher."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf
import pytest
import yaml

from tests.conftest import ROOT

pytestmark = pytest.mark.integration
TIMING = {"solve_ms_median", "solve_ms_p99", "solve_ms_max", "realtime_factor", "train_seconds",
          "update_ms_median"}
GRID = ["+experiment=fig5_trajectories", "model=gp", "seed=0", "radius=4,5",
        "duration=1.0", "rrd=false", "model.data.duration=1.5"]
LAUNCHERS = {
    "joblib": ["hydra/launcher=joblib_batched", "hydra.launcher.n_jobs=2"],  # as the grids
    "hydra_joblib": ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"],  # Hydra's own
    "submitit_local": ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10"],
    "ray": ["hydra/launcher=ray", "+hydra.launcher.ray.init.num_cpus=2",
            "+hydra.launcher.ray.init.include_dashboard=false"],
}


def sweep(tmp: Path, launcher: str, cache: Path | None = None,
          extra: tuple[str, ...] = (), n_jobs: int = 2) -> pd.DataFrame:
    root = tmp / launcher
    env = {**os.environ, "KNODE_BENCH_CACHE": str(cache or root / "cache"),
           "RAY_USAGE_STATS_ENABLED": "0"}
    proc = subprocess.run([sys.executable, "-m", "tasks.closed_loop", "-m", *GRID, *extra,
                           f"study_root={root}", *LAUNCHERS[launcher]], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = pd.read_parquet(root / "fig5_trajectories" / "jobs.parquet")
    assert len(jobs) == n_jobs and (jobs["status"] == "ok").all()
    m = pd.read_parquet(root / "fig5_trajectories" / "metrics.parquet")
    m = m[~m["metric"].isin(TIMING)]
    return m.sort_values(["job", "metric"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def reference_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("launchers")


@pytest.fixture(scope="module")
def reference(reference_root) -> pd.DataFrame:
    return sweep(reference_root, "joblib")


def _hydra_files(root: Path) -> dict[str, object]:
    """Every job's .hydra/*.yaml, with the sweep's root written as ROOT: config.yaml and
    overrides.yaml as text, hydra.yaml as data without what names the launcher."""
    out: dict[str, object] = {}
    for path in sorted(root.glob("fig5_trajectories/*/.hydra/*.yaml")):
        text = path.read_text().replace(str(root), "ROOT")
        if path.name == "hydra.yaml":
            data = yaml.safe_load(text)["hydra"]
            del data["launcher"], data["runtime"]["choices"]["hydra/launcher"]
            data["overrides"]["hydra"] = [o for o in data["overrides"]["hydra"]
                                          if not o.startswith("hydra.launcher")
                                          and not o.startswith("hydra/launcher")]
            text = data
        out[str(path.relative_to(root))] = text
    return out


def test_batched_launcher_runs_jobs_as_hydras_own(reference, reference_root, tmp_path):
    """The grids' launcher (its sweep state shipped once per worker, its leaner run_job)
    writes the same tables and the same .hydra files as Hydra's own joblib launcher (the
    model cache is shared: the comparison is of the launch, not of training)."""
    ours = reference_root / "joblib"
    theirs = sweep(tmp_path, "hydra_joblib", cache=ours / "cache")
    pd.testing.assert_frame_equal(theirs, reference)
    mine, hydras = _hydra_files(ours), _hydra_files(tmp_path / "hydra_joblib")
    assert len(mine) == 6 and mine == hydras


@pytest.mark.parametrize("launcher", [
    "submitit_local", pytest.param("ray", marks=pytest.mark.slow)])
def test_identical_tables_on_every_launcher(launcher, reference, tmp_path):
    pytest.importorskip({"submitit_local": "hydra_plugins.hydra_submitit_launcher",
                         "ray": "hydra_plugins.hydra_ray_launcher"}[launcher])
    pd.testing.assert_frame_equal(sweep(tmp_path, launcher), reference)


def test_launch_order_changes_no_result(tmp_path):
    """Jobs launched leaders first (the sweeper's default: here seed 1 at r=4 before seed 0
    at r=5) and in grid order (no cell keys) write the same tables."""
    two = ("seed=0,1",)  # radius varies fastest: the two orders differ
    first = sweep(tmp_path / "leaders", "joblib", extra=two, n_jobs=4)
    grid = sweep(tmp_path / "grid", "joblib", cache=tmp_path / "leaders" / "joblib" / "cache",
                 extra=(*two, "hydra.sweeper.cell_keys=[]"), n_jobs=4)
    pd.testing.assert_frame_equal(first, grid)
    nums = [yaml.safe_load(next((tmp_path / d / "joblib" / "fig5_trajectories").glob(
        "*radius=4*seed=1*/.hydra/hydra.yaml")).read_text())["hydra"]["job"]["num"]
        for d in ("leaders", "grid")]
    assert nums == [1, 2]  # launched second, as a leader; third in grid order


@pytest.mark.unit
def test_leaders_first_puts_each_groups_first_job_first():
    from knode_bench.config.sweep import leaders_first, sweep_jobs

    jobs = sweep_jobs({"model": "a,b", "radius": "2,3", "seed": "0,1"}, [])
    out = leaders_first(jobs, ["radius"])
    assert out[:4] == [j for j in jobs if "radius=2" in j]  # one per (model, seed)
    assert out[4:] == [j for j in jobs if "radius=3" in j]
    assert leaders_first(jobs, []) == jobs and leaders_first(jobs, ["traj"]) == jobs
    assert leaders_first(jobs, ["seed", "radius"])[:2] == [jobs[0], jobs[4]]  # one per model
    assert leaders_first([["+traj=x", "m=1"], ["traj=y", "m=1"]], ["traj"])[1] == ["traj=y", "m=1"]
    # a study grid: the same jobs, one leader per (level, model, seed)
    node = OmegaConf.load(ROOT / "conf" / "experiment" / "protocol_ablation.yaml")
    grid = sweep_jobs(OmegaConf.to_container(node.hydra.sweeper.params), [],
                      list(node.hydra.sweeper.seed_free))
    cells = OmegaConf.load(ROOT / "conf" / "hydra" / "sweeper" / "skipping.yaml").cell_keys
    ordered = leaders_first(grid, list(cells))
    assert sorted(map(tuple, ordered)) == sorted(map(tuple, grid))
    levels = len(str(node.hydra.sweeper.params.ablation).split(","))
    assert ordered[:levels * 7] == [j for j in ordered[:levels * 7]
                                    if "traj=circle" in j and "radius=2" in j and "speed=0.5" in j]


@pytest.mark.unit
def test_batched_launcher_gives_every_worker_several_batches():
    """The batch size is a ceiling: a small sweep is not split 4 + 2 over two workers."""
    from knode_bench.experiments.launcher import BatchedJoblibLauncher, balanced_batch_size

    assert balanced_batch_size(432, 2, 4) == 4  # a paper grid: the configured batch
    assert balanced_batch_size(16, 2, 4) == 2
    assert balanced_batch_size(6, 2, 4) == 1 and balanced_batch_size(0, 2, 4) == 1
    launched = []

    class Probe(BatchedJoblibLauncher):
        def run_batches(self, work):  # record what the workers would be given
            launched.append([len(b) for b in work])
            return [[f"job {i}" for i, _ in b] for b in work]

    probe = Probe(n_jobs=2, batch_size=4)
    for n in (6, 432, 6):
        assert probe.launch([["seed=0"]] * n, 10) == [f"job {10 + i}" for i in range(n)]
    assert launched == [[1] * 6, [4] * 108, [1] * 6]
    with pytest.MonkeyPatch.context() as mp:  # "auto": Hydra's own joblib launch
        mp.setattr("hydra_plugins.hydra_joblib_launcher._core.launch",
                   lambda launcher, job_overrides, initial_job_idx:
                   launched.append(dict(launcher.joblib)) or [])
        assert Probe(n_jobs=2, batch_size="auto").launch([["seed=0"]] * 6, 0) == []
    assert launched[-1]["batch_size"] == "auto"


@pytest.mark.unit
def test_yaml_text_is_omegaconfs():
    """The .hydra files and config.yaml are written by libyaml: the same text as OmegaConf."""
    from hydra import compose, initialize_config_dir

    from knode_bench.config.schema import register_configs
    from knode_bench.records.provenance import yaml_text
    from tests.conftest import CONF

    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("closed_loop", ["+experiment=closed_loop_grid", "model=knode_paper"],
                      return_hydra_config=True)
    for node in (cfg, cfg.hydra, cfg.hydra.overrides.task, cfg.mpc):
        assert yaml_text(node) == OmegaConf.to_yaml(node)


@pytest.mark.unit
def test_batches_keep_the_job_order():
    from knode_bench.experiments.launcher import batches

    assert batches(list(range(7)), 3) == [[0, 1, 2], [3, 4, 5], [6]]
    assert batches([], 4) == [] and batches([1, 2], 0) == [[1], [2]]


@pytest.mark.unit
def test_the_grids_launcher_is_the_batched_one():
    from hydra import compose, initialize_config_dir

    from knode_bench.config.schema import register_configs
    from tests.conftest import CONF

    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("closed_loop", ["+experiment=closed_loop_grid"], return_hydra_config=True)
    assert cfg.hydra.launcher._target_ == "hydra_plugins.knode_bench_launcher.BatchedJoblibLauncher"
