"""Paper studies: experiment grids, sweep reliability (skip, failures, kill -9), report."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from knode_bench.config.cli import _jobs, preflight
from knode_bench.records.tables import write_parquet
from reports.build import build
from reports.tables import (Display, MissingCell, cell_lookup, cell_values, load_study,
                            nominal_dtw)
from tests.conftest import CONF, ROOT, compose_cfg

pytestmark = pytest.mark.integration

EXPERIMENT_TASK = {"train_models": "train", "open_loop_grid": "open_loop",
                   "closed_loop_grid": "closed_loop", "fig5_trajectories": "closed_loop",
                   "sample_complexity": "closed_loop", "physical_models": "train",
                   "physical_analog": "cascade", "physical_reference": "cascade",
                   "sample_complexity_steps": "closed_loop",
                   "sample_complexity_draws": "closed_loop", "protocol_ablation": "closed_loop",
                   "protocol_ablation_open_loop": "open_loop", "generalisation": "closed_loop",
                   "generalisation_open_loop": "open_loop", "generalisation_lofo": "closed_loop",
                   "online_adaptation": "closed_loop",
                   "rotational_uncertainty": "closed_loop", "cross_plant": "closed_loop",
                   "rotorpy_lag": "closed_loop", "real_flights": "multistep",
                   "rotorpy_motor_knode": "closed_loop", "rotorpy_motor_mismatch": "closed_loop",
                   "rotorpy_shipped": "closed_loop", "rotorpy_shipped_reference": "closed_loop",
                   "real_vehicle_lag": "closed_loop", "cross_plant_shipped": "closed_loop"}
GRID_SIZE = {"train_models": 3, "open_loop_grid": 648, "closed_loop_grid": 864,
             "fig5_trajectories": 9, "sample_complexity": 30, "physical_models": 18,
             "physical_analog": 300, "physical_reference": 30, "sample_complexity_steps": 120,
             "sample_complexity_draws": 60, "protocol_ablation": 1944,
             "protocol_ablation_open_loop": 1296, "generalisation": 864,
             "generalisation_open_loop": 648, "generalisation_lofo": 144,
             "online_adaptation": 108, "rotational_uncertainty": 144, "cross_plant": 36,
             "rotorpy_lag": 288, "real_flights": 42, "rotorpy_motor_knode": 216,
             "rotorpy_motor_mismatch": 216, "rotorpy_shipped": 24,
             "rotorpy_shipped_reference": 24, "real_vehicle_lag": 12, "cross_plant_shipped": 36}
SEEDS = {"physical_analog": 15, "physical_reference": 15, "generalisation_lofo": 1,
         "train_models": 1,  # its seeds train together in one job per model (seeds=[0,1,2])
         "rotorpy_lag": 1, "rotorpy_shipped": 1, "rotorpy_shipped_reference": 1,
         "real_vehicle_lag": 1}  # seeds in the grid (default 3)
TIMING = {"solve_ms_median", "solve_ms_p99", "solve_ms_max", "realtime_factor", "train_seconds",
          "update_ms_median"}


def test_every_experiment_is_listed_and_composes():
    assert {p.stem for p in (CONF / "experiment").glob("*.yaml")} == set(EXPERIMENT_TASK)
    from hydra import initialize_config_dir

    from knode_bench.config.schema import register_configs

    register_configs()
    for name, task in EXPERIMENT_TASK.items():
        cfg = compose_cfg(task, [f"+experiment={name}"])
        assert cfg.study == name
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            jobs = _jobs(task, [f"+experiment={name}"])
        assert len(jobs) == GRID_SIZE[name], name
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            assert (len(_jobs(task, [f"+experiment={name}", "seed=0"]))
                    == GRID_SIZE[name] // SEEDS.get(name, 3))


def test_preflight_checks_the_experiment_grid(capsys):
    with pytest.raises(SystemExit) as exc:
        preflight("closed_loop", ["+experiment=closed_loop_grid", "radius=3,-1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err == "error: radius=-1.0 is invalid; allowed: a number > 0 (m)"


def sweep_cmd(root: Path, *overrides: str, duration: float = 1.0) -> list[str]:
    """A tiny closed-loop study (basic launcher: one process, quick to start)."""
    return [sys.executable, "-m", "tasks.closed_loop", "-m", "+experiment=fig5_trajectories",
            "hydra/launcher=basic", "model=nominal", f"duration={duration}", "rrd=false",
            f"study_root={root}", *overrides]


def sweep(root: Path, *overrides: str, duration: float = 1.0) -> subprocess.CompletedProcess:
    return subprocess.run(sweep_cmd(root, *overrides, duration=duration), cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_sweep_survives_a_failing_job_and_skips_done_ones(tmp_path):
    broken = "traj._target_=knode_bench.trajectories.Circle,tests.helpers.BrokenCircle"
    proc = sweep(tmp_path, "seed=0", broken)
    assert proc.returncode == 0, proc.stderr[-2000:]
    jobs = pd.read_parquet(tmp_path / "fig5_trajectories" / "jobs.parquet")
    status = dict(zip(jobs["overrides"].str.contains("Broken"), jobs["status"]))
    assert status == {False: "ok", True: "failed"}
    assert "bogus" in jobs.loc[jobs["status"] == "failed", "error"].iloc[0]
    ok = jobs[jobs["status"] == "ok"].iloc[0]  # the plant it flew, for the report
    assert (ok["protocol"], ok["drag"]) == ("paper", "paper_closest")
    assert json.loads(ok["drag_params"])["rotor_form"] == "constant"
    again = sweep(tmp_path, "seed=0", broken)
    assert "1 of 2 jobs already done for the same sources: left out before launch" in \
        again.stderr + again.stdout
    jobs2 = pd.read_parquet(tmp_path / "fig5_trajectories" / "jobs.parquet")
    assert jobs2.set_index("job").loc[jobs.loc[jobs.status == "ok", "job"].iloc[0], "reused"]
    assert (jobs2["status"] == "failed").sum() == 1  # redone, and still failing


def _comparable(metrics: pd.DataFrame) -> pd.DataFrame:
    keep = metrics[~metrics["metric"].isin(TIMING)]
    return keep.drop(columns=["run_id"]).sort_values(["job", "metric"]).reset_index(drop=True)


def test_killed_sweep_resumes_without_duplicates_and_repeats_exactly(tmp_path):
    root = tmp_path / "a"
    cmd = sweep_cmd(root, "seed=0,1,2,3", duration=2.0)
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and not list(root.glob("fig5_trajectories/*/job.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(root.glob("fig5_trajectories/*/job.json")), "no job finished before the kill"
    done = sweep(root, "seed=0,1,2,3", duration=2.0)
    assert done.returncode == 0, done.stderr[-2000:]
    jobs = pd.read_parquet(root / "fig5_trajectories" / "jobs.parquet")
    assert len(jobs) == 4 and (jobs["status"] == "ok").all() and jobs["reused"].any()
    metrics = pd.read_parquet(root / "fig5_trajectories" / "metrics.parquet")
    assert not metrics.duplicated(["job", "metric"]).any()
    assert metrics.groupby("job").size().nunique() == 1
    assert not list(root.rglob("*.tmp"))
    twin = sweep(tmp_path / "b", "seed=0,1,2,3", duration=2.0)
    assert twin.returncode == 0
    other = pd.read_parquet(tmp_path / "b" / "fig5_trajectories" / "metrics.parquet")
    pd.testing.assert_frame_equal(_comparable(metrics), _comparable(other))


# --- report builder on hand-made tables --------------------------------------------------

DISPLAY = {"nominal": ("nominal", "nominal MPC"), "gp": ("GP", "GP-MPC"),
           "knode": ("KNODE", "KNODE-MPC")}


def _study_meta(root: Path, name: str, **meta) -> None:
    """The study.parquet a sweep writes from its experiment's meta block."""
    write_parquet(pd.DataFrame([{"study": name, "section": name, **meta}]),
                  root / name / "study.parquet")


def _display(model: str) -> dict:
    label, mpc = DISPLAY[model.removeprefix("cf_")]
    return {"label": label, "mpc_label": mpc, "colour": None}

def _fake_closed_loop(root: Path) -> None:
    """closed_loop_grid with 2 cells; GP-MPC's job in the 4 m cell failed."""
    jobs, metrics = [], []
    for r in (3.0, 4.0):
        for model, dtw in (("nominal", 1.0), ("gp", 0.8), ("knode", 0.2)):
            job = f"model={model},radius={r}"
            failed = model == "gp" and r == 4.0
            jobs.append({"study": "closed_loop_grid", "job": job, "status":
                         "failed" if failed else "ok", "error": "X: boom" if failed else None,
                         "model": model, "traj": "circle", "radius": r, "speed": 1.0, "seed": 0,
                         "seconds": 1.0, "overrides": job, "git_commit": "abc",
                         **_display(model)})
            if not failed:
                solver_fails = 3.0 if (model, r) == ("knode", 3.0) else 0.0
                for metric, value in (("dtw_3d", dtw * r), ("diverged", 0.0),
                                      ("failed_solves", solver_fails)):
                    metrics.append({"run_id": job, "task": "closed_loop", "model": model,
                                    "traj": "circle", "radius": r, "speed": 1.0, "plant": "sim",
                                    "seed": 0, "metric": metric, "value": value,
                                    "job_model": model, "study": "closed_loop_grid",
                                    "job": job, "config_hash": job, "data_fraction": 1.0})
    write_parquet(pd.DataFrame(jobs), root / "closed_loop_grid" / "jobs.parquet")
    _study_meta(root, "closed_loop_grid", baseline="nominal", rival="gp", primary="knode")
    write_parquet(pd.DataFrame(metrics), root / "closed_loop_grid" / "metrics.parquet")


def test_report_never_invents_a_cell(tmp_path):
    _fake_closed_loop(tmp_path)
    study = load_study(tmp_path, "closed_loop_grid")
    cells = [("circle", 3.0, 1.0), ("circle", 4.0, 1.0), ("circle", 5.0, 1.0)]
    gp = cell_values(study, "gp", cells, nominal_dtw(study))
    assert list(gp["status"]) == ["ok", "failed", "missing"]
    assert np.isclose(cell_lookup(gp, cells[0]), 0.8)
    for cell in cells[1:]:
        with pytest.raises(MissingCell):
            cell_lookup(gp, cell)
    knode = cell_values(study, "knode", cells, nominal_dtw(study))
    assert np.allclose(knode["value"][:2], 0.2) and np.isnan(knode["value"][2])
    report = build(tmp_path, tmp_path / "report").read_text()
    # one seed, one cell each: the bootstrap interval has no width; no RMSE in these tables
    assert ("| closed loop, KNODE-MPC vs GP-MPC | 67.8 % | 75.0 % [75.0, 75.0] | 1.00 | n/a "
            "| one seed") in report
    assert "1/2 (incomplete)" in report  # one GP-MPC cell failed: counted, not filled in
    assert "| closed loop, KNODE-MPC vs nominal MPC | 60.2 % | 80.0 %" in report
    assert "X: boom" in report and "open_loop_grid | not run" in report
    assert "| closed_loop_grid | `model=knode,radius=3.0` | solver failures |" in report
    assert (tmp_path / "report" / "figures" / "fig4_closed_loop.png").stat().st_size > 0


def test_report_is_kept_when_no_table_changed(tmp_path, capsys):
    """A re-run with nothing to redo does not redraw the report; any rewritten table does."""
    from reports.build import main

    _fake_closed_loop(tmp_path)
    args = ["--studies", str(tmp_path), "--out", str(tmp_path / "report")]
    assert main(args) == 0
    report = tmp_path / "report" / "REPORT.md"
    first = report.stat().st_mtime_ns
    assert main(args) == 0 and "(kept:" in capsys.readouterr().out
    assert report.stat().st_mtime_ns == first
    _fake_closed_loop(tmp_path)  # the same tables written again: rebuilt
    assert main(args) == 0 and "(kept:" not in capsys.readouterr().out
    assert report.stat().st_mtime_ns > first


def _fake_physical(root: Path) -> None:
    """physical_analog: 4 seeds per framework in two scenarios; one GP-MPC run diverged."""
    jobs, metrics = [], []
    dtw = {"nominal": 0.10, "gp": 0.08, "knode": 0.06}
    for scen, scale in (("training_circle", 1.0), ("large_circle", 2.0)):
        for model in dtw:
            for seed in range(4):
                job = f"model=cf_{model},scenario={scen},seed={seed}"
                jobs.append({"study": "physical_analog", "job": job, "status": "ok",
                             "model": f"cf_{model}", "traj": "circle", "seed": seed,
                             "scenario": scen, "seconds": 1.0, "overrides": job,
                             "git_commit": "abc", **_display(model)})
                diverged = float(model == "gp" and seed == 3 and scen == "large_circle")
                for metric, value in (("dtw_planar", scale * dtw[model] * (1 + 0.1 * seed)),
                                      ("dtw_3d", 1.0), ("diverged", diverged),
                                      ("failed_solves", 0.0)):
                    metrics.append({"run_id": job, "task": "cascade", "model": model,
                                    "traj": "circle", "radius": 0.5, "speed": 0.5,
                                    "plant": "rotorpy_se3", "seed": seed, "metric": metric,
                                    "value": value, "scenario": scen, "job_model": f"cf_{model}",
                                    "study": "physical_analog", "job": job, "config_hash": job,
                                    "data_fraction": 1.0})
    write_parquet(pd.DataFrame(jobs), root / "physical_analog" / "jobs.parquet")
    _study_meta(root, "physical_analog", baseline="cf_nominal", rival="cf_gp",
                primary="cf_knode", training="training_circle")
    write_parquet(pd.DataFrame(metrics), root / "physical_analog" / "metrics.parquet")


def test_physical_section_from_the_study_tables(tmp_path):
    from reports.physical import headlines, paired_ratios, roles, runs

    _fake_physical(tmp_path)
    study = load_study(tmp_path, "physical_analog")
    table = runs(study)
    heads = {k: v for k, _, _, v, _ in headlines(table, roles(study))}
    ratios = {k: r for k, _, _, _, r in headlines(table, roles(study))}
    assert np.isclose(100 * (1 - ratios["train_vs_nominal"].value), heads["train_vs_nominal"])
    # medians over seeds 0-3: factor 1.15; knode 0.06 vs nominal 0.10 -> 40 %
    assert np.isclose(heads["train_vs_nominal"], 40.0)
    assert np.isclose(heads["train_vs_gp"], 25.0)
    # the diverged GP run is left out: gp median over seeds 0-2 of the large circle
    assert np.isclose(heads["gen_vs_gp"], 100 * (1 - 0.06 * 1.15 / (0.08 * 1.1)))
    np.testing.assert_allclose(paired_ratios(table, "large_circle", "cf_knode", "cf_nominal"), 0.6)
    report = build(tmp_path, tmp_path / "report").read_text()
    assert "| training circle, KNODE-MPC vs nominal MPC | 34.1 | 40.0 [" in report
    # the geometric mean of the paired ratios (one generalisation scenario: its 0.6)
    assert "geometric mean of the 1 scenarios' paired ratios (ours) | | 40.0 [40.0, 40.0] |" in report
    assert "medians differ by up to 1.0x between scenarios; its ratio to nominal MPC, 0.600, is close to one scenario's, `large_circle` (0.600; the others: )" in report
    # planar DTW, 3-D DTW (equal here) and RMSE (not recorded) per scenario
    assert "| 4 m circle" not in report and "| 0.600 [0.600, 0.600] | 1.000 [1.000, 1.000] | n/a |" in report
    assert "| 0.5 m circle at 0.5 m/s (training) | 0.1150 [" in report  # nominal MPC's median
    assert "0.600 [0.600, 0.600]" in report and "| 4/3/4 |" in report
    assert "physical_analog | `model=cf_gp,scenario=large_circle,seed=3` | diverged" in report
    for fig in ("fig6_physical_training", "fig7_physical_generalisation"):
        assert (tmp_path / "report" / "figures" / f"{fig}.png").stat().st_size > 0


def test_physical_fit_against_flight_from_hand_made_tables():
    """The learned frameworks' validation losses (their training study) beside their DTW
    ratios on the training circle; the sentence appears only when the better fit flies
    worse."""
    from reports.physical import Roles, fit_against_flight
    from reports.tables import Study

    who = Roles("cf_knode", "cf_nominal", "cf_gp", "training_circle")
    runs = pd.DataFrame([{"scenario": "training_circle", "model": m, "seed": s,
                          "model_seed": s % 3 if m != "cf_nominal" else -1,
                          "dtw_planar": d * (1 + 0.01 * s), "ok": True}
                         for m, d in (("cf_nominal", 1.0), ("cf_knode", 3.0),
                                      ("cf_knode_vel", 0.5)) for s in range(6)])
    losses = {"cf_knode": [0.02, 0.021, 0.022], "cf_knode_vel": [0.05, 0.04, 0.06]}
    metrics = pd.DataFrame([{"job_model": m, "metric": "best_val_loss", "value": v, "seed": k}
                            for m, vals in losses.items() for k, v in enumerate(vals)])
    jobs = pd.DataFrame({"status": ["ok"] * 6, "model": [m for m in losses for _ in range(3)],
                         "seed": [0, 1, 2] * 2})
    trained = Study("physical_models", jobs, metrics, meta={"section": "training"})
    other = Study("train_models", jobs.assign(model="knode"),
                  metrics.assign(job_model="knode"), meta={"section": "training"})
    lines = fit_against_flight([other, trained], runs, who, ["cf_knode", "cf_knode_vel"],
                               Display({}, {}, {}))
    assert "- cf_knode: validation loss 0.021, DTW ratio 3.000" in lines
    assert "- cf_knode_vel: validation loss 0.05, DTW ratio 0.500" in lines
    assert any(line.startswith("The better fit to the logs (cf_knode) is not the better MPC")
               for line in lines)
    swapped = runs.assign(dtw_planar=lambda d: d["dtw_planar"].where(
        d["model"] != "cf_knode", 0.2))
    assert not any(line.startswith("The better fit") for line in fit_against_flight(
        [trained], swapped, who, ["cf_knode", "cf_knode_vel"], Display({}, {}, {})))
    assert fit_against_flight([other], runs, who, ["cf_knode"], Display({}, {}, {})) == []


@pytest.mark.slow
def test_reproduce_quick(tmp_path):
    """make reproduce-quick end to end (its own study root and report; ~3 min)."""
    start = time.perf_counter()
    proc = subprocess.run(["make", "reproduce-quick", "STAMP=", f"PYTHON={sys.executable}",
                           f"QUICK={tmp_path}"], cwd=ROOT, capture_output=True, text=True,
                          timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = (tmp_path / "report" / "REPORT.md").read_text()
    assert "## Paper vs measured" in report and "None: every job" in report
    for fig in ("fig3_open_loop", "fig4_closed_loop", "fig5_trajectories", "solve_times",
                "table1_sample_complexity", "fig6_physical_training",
                "fig7_physical_generalisation"):
        assert (tmp_path / "report" / "figures" / f"{fig}.png").exists()
    assert (tmp_path / "report" / "flights.rrd").stat().st_size > 0
    print(f"reproduce-quick: {time.perf_counter() - start:.0f} s")


def test_source_key_follows_the_sources_not_the_override_order(tmp_path):
    from knode_bench.experiments.sweeper import config_sources_hash, source_key

    extra = tmp_path / "conf"
    (extra / "traj").mkdir(parents=True)
    (extra / "traj" / "x.yaml").write_text("_target_: a.B\n")
    search = [f"file://{extra}"]
    key = source_key("closed_loop", ["seed=0", "model=gp"], search)
    assert key == source_key("closed_loop", ["model=gp", "seed=0"], search)
    assert key != source_key("open_loop", ["seed=0", "model=gp"], search)
    assert key != source_key("closed_loop", ["seed=1", "model=gp"], search)
    (extra / "traj" / "x.yaml").write_text("_target_: a.C\n")
    config_sources_hash.cache_clear()
    assert key != source_key("closed_loop", ["seed=0", "model=gp"], search)


def test_source_key_ignores_comments_but_not_values_schemas_or_package_headers(tmp_path):
    """A comment or docstring edit keeps a no-op re-run a no-op; what changes a job's
    composed config (a value, a schema default or type, a ``# @package`` header) does not."""
    from dataclasses import dataclass

    from hydra.core.config_store import ConfigStore

    from knode_bench.experiments.sweeper import config_sources_hash, source_key

    extra = tmp_path / "conf"
    (extra / "traj").mkdir(parents=True)
    yaml_file = extra / "traj" / "x.yaml"
    search = [f"file://{extra}"]

    def key_now() -> str:
        config_sources_hash.cache_clear()
        return source_key("closed_loop", ["seed=0"], search)

    yaml_file.write_text("_target_: a.B\nradius: 2.0\n")
    key = key_now()
    yaml_file.write_text("# a comment\n_target_: a.B   # why\nradius: 2.0\n")
    assert key_now() == key
    yaml_file.write_text("_target_: a.B\nradius: 3.0\n")
    assert key_now() != key
    yaml_file.write_text("# @package _global_\n_target_: a.B\nradius: 2.0\n")
    assert key_now() != key
    yaml_file.write_text("_target_: a.B\nradius: 2.0\n")
    assert key_now() == key

    @dataclass
    class IntConf:
        n: int = 1

    @dataclass
    class FloatConf:
        n: float = 1

    store = ConfigStore.instance()
    try:
        store.store(group="sweeper_key_test", name="s", node=IntConf)
        with_schema = key_now()
        assert with_schema != key
        store.store(group="sweeper_key_test", name="s", node=FloatConf)
        assert key_now() != with_schema  # same value, another type
    finally:
        store.repo.pop("sweeper_key_test", None)
        config_sources_hash.cache_clear()
    assert key_now() == key


def test_a_study_with_nothing_to_redo_is_not_launched(tmp_path):
    """The pipeline's check before launch agrees with the sweeper's markers."""
    from knode_bench.experiments.pipeline import StudySpec, command, pending_dirnames

    def pending_jobs(*args, **kwargs):  # (jobs, pending jobs)
        total, names = pending_dirnames(*args, **kwargs)
        return total, len(names)

    grid = ("seed=0", "model=nominal", "duration=1.0", "rrd=false", "hydra/launcher=basic")
    spec = StudySpec("fig5_trajectories", "closed_loop", "paper", 40, "Fig. 5", grid)
    assert pending_jobs(spec, tmp_path, quick=True) == (1, 1)
    proc = subprocess.run(command(spec, tmp_path, quick=True), cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert pending_jobs(spec, tmp_path, quick=True) == (1, 0)
    assert pending_jobs(spec, tmp_path, quick=True, extra=["seed=1"]) == (1, 1)


def test_a_pipeline_run_that_reuses_everything_leaves_its_timing_table(tmp_path, monkeypatch):
    """The timing table keeps the time of the run that did the work; a re-run with nothing
    to redo does not rewrite it (so the report built from it is kept too)."""
    from knode_bench.experiments import pipeline

    spec = pipeline.StudySpec("fig5_trajectories", "closed_loop", "paper", 40, "Fig. 5")
    monkeypatch.setattr(pipeline, "discover", lambda: [spec])
    monkeypatch.setattr(pipeline, "pending_dirnames", lambda *a, **k: (9, []))
    earlier = pd.DataFrame([{"study": spec.name, "scope": "paper", "task": spec.task,
                             "quick": False, "jobs": 9, "launched": 9, "status": "ok",
                             "returncode": 0, "seconds": 21.0, "finished": 1.0}])
    write_parquet(earlier, tmp_path / "pipeline.parquet")
    before = (tmp_path / "pipeline.parquet").stat().st_mtime_ns
    table = pipeline.run("paper", tmp_path)
    assert table["seconds"].tolist() == [21.0]
    assert (tmp_path / "pipeline.parquet").stat().st_mtime_ns == before


def test_a_paper_run_keeps_the_timing_of_the_studies_beyond_it(tmp_path, monkeypatch):
    """make reproduce-paper after make reproduce-all: the beyond studies keep their rows
    (their last run's time), the paper study's row is the new run's, in the table's order;
    a study whose YAML is gone is dropped."""
    from knode_bench.experiments import pipeline

    paper = pipeline.StudySpec("fig5_trajectories", "closed_loop", "paper", 40, "Fig. 5")
    beyond = pipeline.StudySpec("cross_plant", "closed_loop", "beyond", 300, "Cross-plant")
    monkeypatch.setattr(pipeline, "discover", lambda: [paper, beyond])
    monkeypatch.setattr(pipeline, "pending_dirnames",
                        lambda *a, **k: (9, [f"job{i}" for i in range(9)]))
    monkeypatch.setattr(pipeline, "run_in_process", lambda cmd: 0)

    def row(name, seconds):
        return {"study": name, "scope": "paper", "task": "closed_loop", "quick": False,
                "jobs": 9, "launched": 9, "status": "ok", "returncode": 0,
                "seconds": seconds, "finished": 1.0}

    write_parquet(pd.DataFrame([row("fig5_trajectories", 21.0), row("cross_plant", 118.0),
                                row("removed_study", 5.0)]), tmp_path / "pipeline.parquet")
    table = pipeline.run("paper", tmp_path)
    assert table["study"].tolist() == ["fig5_trajectories", "cross_plant"]
    assert table["seconds"].iloc[1] == 118.0 and table["seconds"].iloc[0] != 21.0
    assert pd.read_parquet(tmp_path / "pipeline.parquet")["study"].tolist() == \
        ["fig5_trajectories", "cross_plant"]


def test_quick_grids_share_the_overrides_of_conf_quick_yaml(tmp_path):
    """--quick puts conf/quick.yaml's overrides (a small training budget) before each
    study's own quick grid; without --quick the command has neither."""
    from knode_bench.experiments.pipeline import StudySpec, command, quick_overrides

    shared = quick_overrides()
    assert any(o.startswith("+train_epochs=") for o in shared)
    spec = StudySpec("fig5_trajectories", "closed_loop", "paper", 40, "Fig. 5", ("seed=0",))
    quick = command(spec, tmp_path, quick=True)
    assert quick[-len(shared) - 1:] == [*shared, "seed=0"]
    assert not set(shared) & set(command(spec, tmp_path, quick=False))


def test_train_epochs_replaces_every_knode_models_epochs_and_leaves_paper_hashes_alone():
    """+train_epochs=N (quick runs) sets the epochs of every KNODE model, whatever its own
    number; unset, each model keeps its own (and so its training-setup hash)."""
    from knode_bench.training.build import model_key

    from tests.conftest import compose_cfg

    for model, own in (("knode", 30), ("knode_extended", 100), ("knode_paper", 200),
                       ("knode_xu", 200)):
        paper = compose_cfg("train", [f"model={model}"])
        quick = compose_cfg("train", [f"model={model}", "+train_epochs=7"])
        assert paper.model.training.epochs == own and quick.model.training.epochs == 7
        assert model_key("KNODEModel", paper.model) != model_key("KNODEModel", quick.model)
        literal = compose_cfg("train", [f"model={model}", f"model.training.epochs={own}"])
        assert model_key("KNODEModel", paper.model) == model_key("KNODEModel", literal.model)


@pytest.mark.slow  # ~90 s: two datasets and seven small models, twice
def test_studies_in_one_process_give_the_tables_of_a_process_each(tmp_path):
    """With ``--lanes 1`` the pipeline runs every study in its own (the pipeline's) process
    and sweep workers; with ``--isolated`` each study gets a fresh process. Two studies, the
    second training its models in the workers the first left behind: the same metrics."""
    tiny = ["seed=0", "duration=1.0", "rrd=false", "+train_epochs=2", "radius=3",
            "hydra.launcher.n_jobs=2"]
    tables = {}
    for mode in ("in_process", "isolated"):
        root = tmp_path / mode
        env = {**os.environ, "KNODE_BENCH_CACHE": str(root / "cache")}
        args = ["--lanes", "1"] + (["--isolated"] if mode == "isolated" else [])
        proc = subprocess.run([sys.executable, "-m", "knode_bench.experiments.pipeline", *tiny,
                               *args, "--root", str(root), "--only", "fig5_trajectories",
                               "sample_complexity"],
                              cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        runs = pd.read_parquet(root / "pipeline.parquet")
        assert (runs["status"] == "ok").all() and len(runs) == 2
        for study in ("fig5_trajectories", "sample_complexity"):
            m = pd.read_parquet(root / study / "metrics.parquet")
            tables[mode, study] = m[~m["metric"].isin(TIMING)] \
                .sort_values(["job", "metric"]).reset_index(drop=True)
    for study in ("fig5_trajectories", "sample_complexity"):
        assert len(tables["in_process", study]) > 0
        pd.testing.assert_frame_equal(tables["in_process", study], tables["isolated", study],
                                      check_exact=True)


def test_lanes_give_the_tables_of_one_study_at_a_time(tmp_path):
    """``--lanes 2`` (the default: studies side by side, one sweep worker each on 2 cores,
    so the jobs run in the lane processes themselves, study after study) gives the metrics
    of ``--lanes 1`` (one study at a time, every worker); the timing table records the lanes
    and the report's total counts overlapping studies once."""
    from reports.summary import covered_seconds

    tiny = ["seed=0", "duration=1.0", "rrd=false", "model=nominal", "radius=3", "speed=1.0"]
    studies = ["closed_loop_grid", "fig5_trajectories", "rotorpy_lag"]
    tables = {}
    for lanes in ("1", "2"):
        root = tmp_path / f"lanes{lanes}"
        env = {**os.environ, "KNODE_BENCH_CACHE": str(tmp_path / "cache"),
               "LOKY_MAX_CPU_COUNT": "2"}
        proc = subprocess.run([sys.executable, "-m", "knode_bench.experiments.pipeline", *tiny,
                               "--scope", "all", "--lanes", lanes, "--root", str(root),
                               "--only", *studies],
                              cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        runs = pd.read_parquet(root / "pipeline.parquet")
        assert runs["study"].tolist() == studies and (runs["status"] == "ok").all()
        assert (runs["lanes"] == int(lanes)).all()
        # finished is an epoch time (~1.8e9 s): float64 resolves it to ~2.4e-7 s, so the
        # union of intervals built from it may exceed the sum by that much
        assert covered_seconds(runs) <= runs["seconds"].sum() + 1e-3
        for study in studies:
            m = pd.read_parquet(root / study / "metrics.parquet")
            tables[lanes, study] = m[~m["metric"].isin(TIMING)] \
                .sort_values(["job", "metric"]).reset_index(drop=True)
    for study in studies:
        assert len(tables["1", study]) > 0
        pd.testing.assert_frame_equal(tables["1", study], tables["2", study], check_exact=True)


@pytest.mark.unit
def test_the_reports_total_counts_overlapping_studies_once():
    """Studies one after another: their times add up; side by side: the time any ran."""
    from reports.summary import covered_seconds

    one_by_one = pd.DataFrame({"seconds": [10.0, 5.0], "finished": [110.0, 115.0]})
    side_by_side = pd.DataFrame({"seconds": [10.0, 6.0, 3.0, np.nan],
                                 "finished": [110.0, 106.0, 200.0, 300.0]})
    assert covered_seconds(one_by_one) == 15.0
    assert covered_seconds(side_by_side) == 13.0  # [100, 110] and [197, 200]


@pytest.mark.unit
def test_the_skipping_sweeper_survives_a_plugin_scan_in_its_process():
    """A launcher that runs a job in the launching process (joblib with one worker: every
    lane on 2 cores) restores Hydra's singletons, which scans the plugins again and
    re-executes Hydra's BasicSweeper module; the next study's sweeper must still build."""
    from hydra.core.plugins import Plugins
    from hydra.core.singleton import Singleton

    Plugins.instance()
    from hydra_plugins.knode_bench_sweeper import SkippingSweeper

    Singleton.set_state(Singleton.get_state())  # what the job in this process does
    sweeper = SkippingSweeper(max_batch_size=None, params={"seed": "0,1"},
                              seed_free=["model=nominal"])
    assert sweeper.params == {"seed": "0,1"} and sweeper.seed_free == ["model=nominal"]
    assert sweeper.batch_index == 0 and sweeper.overrides is None


def test_a_study_run_in_process_reports_bad_input_as_its_exit_status(capsys, monkeypatch):
    """In the pipeline's process a study's bad input is its exit status 2 (the one-line
    error), not the end of the pipeline."""
    from knode_bench.experiments.pipeline import run_in_process

    monkeypatch.delitem(sys.modules, "tasks.closed_loop", raising=False)  # runpy runs it afresh
    argv = sys.argv[:]
    assert run_in_process([sys.executable, "-m", "tasks.closed_loop", "radius=-1"]) == 2
    assert sys.argv == argv
    assert capsys.readouterr().err.strip() == \
        "error: radius=-1.0 is invalid; allowed: a number > 0 (m)"
