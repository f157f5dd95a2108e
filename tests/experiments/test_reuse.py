"""What a sweep worker reuses from one job to the next, and that reusing changes no number:
built components, OCPs, compiled steps, the resolved config, the open-loop flight."""

from __future__ import annotations

import json

import numpy as np
import pytest
from omegaconf import OmegaConf
from omegaconf.errors import ReadonlyConfigError

from knode_bench import codegen
from knode_bench.config.resolved import frozen_job, resolved, resolved_node
from knode_bench.control.mpc import MPC
from knode_bench.control.ocp import CostWeights, build_ocp
from knode_bench.control.solvers import RTISolver
from knode_bench.experiments import common
from knode_bench.experiments.common import build
from knode_bench.experiments.open_loop import run_open_loop
from knode_bench.models import NominalModel
from knode_bench.physics.params import VehicleParams
from knode_bench.records.cache import cached_arrays
from knode_bench.records.provenance import config_hash, config_yaml
from tests.conftest import compose_cfg
from tests.training.test_learned import TINY_GP, TINY_KNODE

pytestmark = pytest.mark.unit


def test_reusable_components_are_built_once_per_node():
    cfg = compose_cfg(overrides=["radius=3"])
    assert build(cfg, "vehicle") is build(cfg, "vehicle")
    assert build(cfg, "traj") is build(cfg, "traj") and build(cfg, "plant") is build(cfg, "plant")
    other = compose_cfg(overrides=["radius=4"])
    assert build(other, "traj") is not build(cfg, "traj")  # another node, another object
    assert build(other, "traj").radius == 4.0
    solver = build(cfg, "mpc")
    assert solver is not build(cfg, "mpc")  # an MPC (partial) has state: never shared
    assert build(cfg, "plant", name="x") is not build(cfg, "plant")  # arguments: built afresh


def test_a_stateful_component_is_never_shared():
    cfg = compose_cfg("cascade")
    assert build(cfg, "mocap") is not build(cfg, "mocap")
    assert build(cfg, "plant") is not build(cfg, "plant")  # RotorPy: reset/step state


@pytest.mark.integration
def test_a_loaded_model_is_reused_until_its_file_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    cfg = compose_cfg(overrides=["model=knode_extended", *TINY_KNODE])
    a = build(cfg, "model")
    assert build(cfg, "model") is a
    meta_path = a.source_files[1]
    meta = json.loads(meta_path.read_text())
    meta_path.write_text(json.dumps(meta))  # rewritten (same numbers): not the same file
    b = build(cfg, "model")
    assert b is not a and build(cfg, "model") is b
    np.testing.assert_array_equal(a.xdot(np.ones(12), np.ones(4)), b.xdot(np.ones(12), np.ones(4)))
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "other"))
    forced = compose_cfg(overrides=["model=gp", *TINY_GP, "+model.force=true"])
    assert build(forced, "model") is not build(forced, "model")  # a rebuild asked for


def test_ocp_is_built_once_per_model_and_settings():
    v = VehicleParams()
    model = NominalModel(v)
    a = build_ocp(model, v, 20, 0.05, CostWeights())
    assert build_ocp(model, v, 20, 0.05, CostWeights()) is a
    assert build_ocp(model, v, 19, 0.05, CostWeights()) is not a
    assert build_ocp(model, v, 20, 0.05, CostWeights(thrust=11.0)) is not a
    assert build_ocp(NominalModel(v), v, 20, 0.05, CostWeights()) is not a


def test_shifted_and_states_equal_unpack_and_pack(rng):
    v = VehicleParams()
    ocp = build_ocp(NominalModel(v), v, 7, 0.05, CostWeights())
    w = rng.normal(size=ocp.w.shape[0])
    xs, forces = ocp.unpack(w)
    np.testing.assert_array_equal(ocp.states(w), xs)
    expected = ocp.pack(np.vstack([xs[1:], xs[-1:]]), np.vstack([forces[1:], forces[-1:]]))
    np.testing.assert_array_equal(ocp.shifted(w), expected)


def test_native_results_are_fresh_arrays(rng):
    if not codegen.can_compile():
        pytest.skip("no C compiler")
    x, y = codegen.ca.SX.sym("x", 3), codegen.ca.SX.sym("y", 2, 2)
    fn = codegen.ca.Function("nat_probe", [x, y], [2 * x, codegen.ca.mtimes(y, y)])
    nat = codegen.native(fn)
    a, m = rng.normal(size=3), rng.normal(size=(2, 2))
    first = nat(a, m)
    first[0][:] = 0.0
    second = nat(a, m)
    np.testing.assert_array_equal(np.asarray(second[0]).ravel(), 2 * a)
    np.testing.assert_allclose(second[1], m @ m, rtol=1e-15)
    with pytest.raises(ValueError, match="input 0 must have 3x1 entries"):
        nat(np.ones(4), m)


def test_a_job_config_is_read_only_and_resolved_once():
    cfg = compose_cfg(overrides=["model=knode"])
    with frozen_job(cfg):
        assert resolved(cfg) is resolved(cfg)
        with pytest.raises(ReadonlyConfigError):
            cfg.radius = 2.0
        inside = config_hash(cfg)
    cfg.radius = 2.0  # writable again afterwards, and resolved afresh
    assert resolved(cfg)["radius"] == 2.0 and config_hash(cfg) != inside
    assert config_yaml(cfg) == OmegaConf.to_yaml(cfg, resolve=True)


def test_components_are_built_from_the_job_config_resolved_once():
    """Inside a job a component's node is the subtree of the job's resolved config (no
    second resolution), equal to resolving the node alone; outside, resolved afresh."""
    cfg = compose_cfg(overrides=["model=knode", "traj=lemniscate", "radius=5"])
    keys = ("vehicle", "traj", "plant", "model", "mpc")
    alone = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in keys}
    assert {k: resolved_node(cfg, k) for k in keys} == alone
    with frozen_job(cfg):
        for k in keys:
            assert resolved_node(cfg, k) is resolved(cfg)[k] and resolved_node(cfg, k) == alone[k]
        built = build(cfg, "traj")
    assert resolved_node(cfg, "radius") == 5.0 and build(cfg, "traj") is built  # reusable
    with frozen_job(cfg):
        assert build(cfg, "mpc").func is MPC
    assert resolved(cfg)["model"] == alone["model"]  # nothing built changed the job's config


def test_cached_arrays_are_made_once(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path))
    calls = []

    def make():
        calls.append(1)
        return {"t": np.arange(3.0), "x": np.eye(2)}

    a = cached_arrays("probe", {"k": 1}, make)
    b = cached_arrays("probe", {"k": 1}, make)
    c = cached_arrays("probe", {"k": 2}, make)
    assert len(calls) == 2 and set(a) == {"t", "x"}
    np.testing.assert_array_equal(a["x"], b["x"])
    np.testing.assert_array_equal(c["t"], a["t"])
    assert sorted(p.suffix for p in (tmp_path / "probe").iterdir() if p.stem[0] != ".") \
        == [".json", ".json", ".lock", ".lock", ".npz", ".npz"]


@pytest.mark.integration
def test_open_loop_jobs_of_one_cell_share_one_recorded_flight(tmp_path, monkeypatch):
    """The second model of a grid cell reads the first one's flight and nominal's score of
    it: the same numbers for nominal as when it flies and scores itself (a fresh cache)."""
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    over = ["duration=2.0", "radius=3", "speed=1.0"]
    a = run_open_loop(compose_cfg("open_loop", [f"output_dir={tmp_path / 'a'}", "model=gp",
                                                *TINY_GP, *over]))
    assert len(list((tmp_path / "cache" / "flights").glob("*.npz"))) == 1
    b = run_open_loop(compose_cfg("open_loop", [f"output_dir={tmp_path / 'b'}", "model=nominal",
                                                *over]))
    assert len(list((tmp_path / "cache" / "flights").glob("*.npz"))) == 1
    assert len(list((tmp_path / "cache" / "open_loop_nominal").glob("*.npz"))) == 1
    assert a["metrics"]["nominal"] == b["metrics"]["nominal"]
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "fresh"))
    c = run_open_loop(compose_cfg("open_loop", [f"output_dir={tmp_path / 'c'}", "model=nominal",
                                                *over]))
    assert c["metrics"]["nominal"] == b["metrics"]["nominal"]


def test_rotorpy_plants_share_their_compiled_inner_period():
    from knode_bench.plants.base import SetPoint
    from knode_bench.plants.rotorpy import RotorPyPlant

    a, b = RotorPyPlant(param_overrides={"mass": 0.032}), RotorPyPlant(param_overrides={"mass": 0.032})
    c = RotorPyPlant(param_overrides={"mass": 0.031})
    for p in (a, b, c):
        p.reset(np.zeros(3))
        p.step(SetPoint(np.zeros(3), np.zeros(3), np.zeros(3)))
    assert a._inner is b._inner and a._inner is not c._inner
    np.testing.assert_array_equal(a._s, b._s)


def test_an_mpc_from_a_reused_model_flies_as_a_fresh_one():
    v = VehicleParams()
    model = NominalModel(v)
    x, xref = np.zeros(12), np.zeros((21, 12))
    xref[:, 0] = 0.1
    steps = []
    for m in (model, model, NominalModel(v)):
        mpc = MPC(m, v, RTISolver())
        steps.append([mpc.step(x, xref).u for _ in range(3)])
    np.testing.assert_array_equal(steps[0], steps[1])
    np.testing.assert_array_equal(steps[0], steps[2])
    assert common.REUSE_SIZE >= 4


def test_a_reused_study_gets_its_experiments_current_metadata(tmp_path):
    """Metadata is in no hash: the pipeline rewrites a reused study's study.parquet from
    the experiment YAML, so a meta edit reaches the report without rerunning a job."""
    import pandas as pd

    from knode_bench.experiments.pipeline import discover, refresh_meta

    study = next(s for s in discover() if s.name == "physical_analog")
    (tmp_path / "physical_analog").mkdir()
    refresh_meta(study, tmp_path)
    meta = pd.read_parquet(tmp_path / "physical_analog" / "study.parquet").iloc[0]
    assert meta["reference"] == "cf_knode_ref" and meta["primary"] == "cf_knode"
    assert meta["task"] == "cascade" and meta["study"] == "physical_analog"
    path = tmp_path / "physical_analog" / "study.parquet"
    stamp = path.stat().st_mtime_ns
    refresh_meta(study, tmp_path)  # unchanged meta: the file (and the report's reuse) stays
    assert path.stat().st_mtime_ns == stamp
