"""The closed-loop task end to end in seconds, with tiny overrides into tmp_path."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from knode_bench.experiments.closed_loop import run_closed_loop
from knode_bench.physics.layout import INPUT_NAMES, STATE_NAMES
from knode_bench.records.tables import METRIC_COLUMNS
from tests.conftest import ROOT, compose_cfg

pytestmark = pytest.mark.integration


def run(tmp_path, *overrides):
    cfg = compose_cfg(overrides=[f"output_dir={tmp_path}", "progress=false", *overrides])
    return run_closed_loop(cfg)


def test_records_are_complete(tmp_path):
    res = run(tmp_path, "duration=1.0", "traj=lemniscate", "radius=3", "seed=7")
    steps = pd.read_parquet(tmp_path / "steps.parquet")
    assert len(steps) == 20
    expected = {"t", *STATE_NAMES, *(f"ref_{s}" for s in STATE_NAMES), *INPUT_NAMES,
                "solve_time_ms", "iterations", "status", "success", "fallback", "seed"}
    assert expected <= set(steps.columns)
    metrics = pd.read_parquet(tmp_path / "metrics.parquet")
    assert list(metrics.columns) == list(METRIC_COLUMNS)
    assert {"dtw_3d", "dtw_planar", "rmse", "max_error", "solve_ms_median", "solve_ms_p99",
            "failed_solves"} <= set(metrics.metric)
    assert np.isfinite(metrics.value).all()
    assert (metrics.seed == 7).all() and (metrics.traj == "lemniscate").all()
    assert (metrics.radius == 3.0).all() and (metrics.model == "nominal").all()
    prov = json.loads((tmp_path / "provenance.json").read_text())
    assert prov["seed"] == 7 and prov["git_commit"] and prov["config_hash"]
    assert prov["packages"]["torch"] != "absent" and prov["packages"]["casadi"] == prov["casadi"]
    assert prov["machine"]["arch"] and prov["machine"]["simd"]
    assert (tmp_path / "config.yaml").read_text().count("radius: 3.0") >= 1
    assert (tmp_path / "run.rrd").stat().st_size > 1000
    assert res["metrics"]["failed_solves"] == 0


def test_same_config_same_numbers(tmp_path):
    a = run(tmp_path / "a", "duration=1.0", "rrd=false")["metrics"]
    b = run(tmp_path / "b", "duration=1.0", "rrd=false")["metrics"]
    for key in ("dtw_3d", "rmse", "max_error"):
        assert a[key] == b[key]


def test_drag_is_what_nominal_mpc_misses(tmp_path):
    free = run(tmp_path / "free", "duration=6.0", "plant=sim_nodrag", "rrd=false")["metrics"]
    drag = run(tmp_path / "drag", "duration=6.0", "plant=sim_drag", "rrd=false")["metrics"]
    oracle = run(tmp_path / "oracle", "duration=6.0", "model=oracle", "rrd=false")["metrics"]
    assert free["dtw_3d"] < 0.1 * drag["dtw_3d"]
    assert free["rmse"] < 0.05 * drag["rmse"]
    assert oracle["rmse"] < 0.05 * drag["rmse"]  # knowing the drag removes the lag
    assert drag["rmse"] > 0.03  # drag is material for this vehicle at 1 m/s


@pytest.mark.parametrize("mpc", ["exact", "sqp"])
def test_other_schemes_fly(tmp_path, mpc):
    m = run(tmp_path, "duration=0.5", f"mpc={mpc}", "rrd=false")["metrics"]
    assert m["failed_solves"] == 0 and np.isfinite(m["dtw_3d"])


def test_multirun_sweep(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "tasks.closed_loop", "-m", "traj=circle,lemniscate",
         "radius=2", "duration=0.5", "rrd=false", "progress=false",
         f"hydra.sweep.dir={tmp_path}"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    tables = sorted(tmp_path.glob("*/metrics.parquet"))
    assert len(tables) == 2
    df = pd.concat(pd.read_parquet(t) for t in tables)
    assert set(df.traj) == {"circle", "lemniscate"}


@pytest.mark.unit
def test_task_modules_leave_hydras_plugins_to_its_scan():
    """Importing a task must not import Hydra's core plugins or ours: Hydra's plugin scan
    executes those modules again, and a sweeper subclass made from the first copy of
    BasicSweeper then fails to construct (``python -m tasks.open_loop -m`` broke so)."""
    tasks = sorted(p.stem for p in (ROOT / "tasks").glob("*.py") if p.stem != "__init__")
    code = ("import sys\n"
            f"for t in {tasks!r}:\n"
            "    __import__('tasks.' + t)\n"
            "bad = sorted(m for m in sys.modules if m.startswith(('hydra._internal.core_plugins',"
            " 'hydra_plugins', 'knode_bench.experiments.sweeper')))\n"
            "print(','.join(bad))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "", f"imported at task import: {proc.stdout.strip()}"
