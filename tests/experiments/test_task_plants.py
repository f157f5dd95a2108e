"""Every (task, plant) pair either runs or is refused before any work with one line naming
the plants the task can use. Tasks and plants are enumerated from tasks/ and conf/plant/."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

from knode_bench.config.cli import preflight
from knode_bench.config.validation import plant_options
from knode_bench.experiments.jobs import run_job
from tests.conftest import CONF, ROOT, compose_cfg

pytestmark = pytest.mark.integration

TASKS = sorted(p.stem for p in (ROOT / "tasks").glob("*.py") if p.stem != "__init__")
NO_PLANT = {"import_flights"}  # tasks that read a data source, not a plant
PLANTS = sorted(p.stem for p in (CONF / "plant").glob("*.yaml"))
# Tiny settings per task so that an accepted pair runs in seconds (not which pairs run).
TINY = {
    "closed_loop": ["duration=0.3"],
    "open_loop": ["duration=0.5", "model=nominal"],
    "train": ["model=knode_extended", "model.training.epochs=2", "model.architecture.hidden=[4]",
              "model.data.duration=1.0", "model.data.train=[{radius:3.0,speed:1.0}]",
              "model.data.validation=[{radius:4.0,speed:1.0}]"],
    "generate_data": ["data.duration=0.5", "data.train=[{radius:3.0,speed:1.0}]"],
    "cascade": ["model=cf_nominal", "duration=0.3"],
    "cascade_open_loop": ["model=cf_nominal", "duration=0.5", "window=0.2"],
    "multistep": ["model=physics_rates_held", "bootstrap=20", "horizon=10", "duration=1.0"],
    "import_flights": [],  # reads its source (a synthetic dataset: test_a_source_task_runs)
}


def test_every_task_and_plant_is_covered():
    assert set(TINY) == set(TASKS) and {"sim_drag", "rotorpy", "rotorpy_se3", "recorded"} <= set(PLANTS)


def _nanodrone(tmp: Path) -> Path:
    """A synthetic dataset in the real flights' raw format (tests/plants/test_nanodrone)."""
    from tests.plants.test_nanodrone import synthetic_raw, write_dataset

    return write_dataset(tmp / "data", {
        f"{f}_20251017_run{i}": synthetic_raw(n=1200, seed=i) for i in (1, 2)
        for f in ("melon", "multisine", "random1", "random2", "square")})


def _recorded(tmp: Path) -> list[str]:
    from tests.helpers import synthetic_log

    paths = []
    for split, radius in (("train", 0.5), ("val", 0.75), ("test", 0.3)):
        paths.append(f"{{path:{tmp / f'{split}.parquet'},split:{split}}}")
        synthetic_log(radius=radius).to_parquet(tmp / f"{split}.parquet")
    return [f"plant.flights=[{','.join(paths)}]"]


@pytest.mark.parametrize("task", sorted(set(TASKS) - NO_PLANT))
@pytest.mark.parametrize("plant", PLANTS)
def test_task_plant_pair_runs_or_is_refused_in_one_line(task, plant, tmp_path, monkeypatch,
                                                        capsys):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    module = importlib.import_module(f"tasks.{task}")
    argv = [f"plant={plant}", *TINY[task], *(_recorded(tmp_path) if plant == "recorded" else [])]
    if plant == "nanodrone":
        argv.append(f"plant.root={_nanodrone(tmp_path)}")
    try:
        preflight(module.CONFIG, argv)
    except SystemExit as exc:
        err = capsys.readouterr().err.strip()
        assert exc.code == 2 and len(err.splitlines()) == 1, err
        assert f"plant={plant} is invalid for " in err and "; allowed: " in err, err
        allowed = err.split("; allowed: ")[1].split(", ")
        assert plant not in allowed and set(allowed) <= set(PLANTS), err
        assert not list(tmp_path.glob("out*"))
        return
    cfg = compose_cfg(module.CONFIG, [*argv, f"output_dir={tmp_path / 'out'}", "progress=false",
                                      "rrd=false"] if "rrd" in compose_cfg(module.CONFIG)
                      else [*argv, f"output_dir={tmp_path / 'out'}", "progress=false"])
    result = run_job(cfg, module.BODY)
    assert result["status"] == "ok" and (tmp_path / "out" / "job.json").exists()


@pytest.mark.parametrize("task", sorted(NO_PLANT))
def test_a_source_task_runs(task, tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    module = importlib.import_module(f"tasks.{task}")
    argv = [f"source.root={_nanodrone(tmp_path)}", *TINY[task]]
    preflight(module.CONFIG, argv)
    cfg = compose_cfg(module.CONFIG, [*argv, f"output_dir={tmp_path / 'out'}", "progress=false"])
    result = run_job(cfg, module.BODY)
    assert result["status"] == "ok" and (tmp_path / "out" / "flights.parquet").exists()


def test_plant_options_follow_the_declared_interfaces():
    assert plant_options(("sampled",)) == ["rotorpy", "rotorpy_brushless", "sim_drag", "sim_nodrag"]
    assert plant_options(("setpoint", "logs")) == ["recorded", "rotorpy_se3"]
