"""Learned models: learning sanity, model files round-trip, clear errors, tasks end to end."""

from __future__ import annotations

import json

import casadi as ca
import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from knode_bench.experiments.common import build

from knode_bench.experiments.closed_loop import run_closed_loop
from knode_bench.experiments.generate_data import run_generate_data
from knode_bench.experiments.open_loop import run_open_loop
from knode_bench.experiments.train import run_train
from knode_bench.models.io import ModelFileError, load_model, save_model
from knode_bench.physics.dynamics import nominal_xdot
from knode_bench.training.data import load_or_generate
from knode_bench.training.gp import fit_gp
from knode_bench.training.knode import KNODETraining, train_knode
from tests.conftest import compose_cfg

pytestmark = pytest.mark.integration

# tiny training setups: seconds, not minutes
TINY_DATA = ["model.data.duration=2.0",
             "model.data.train=[{radius:3.0,speed:1.0},{radius:2.0,speed:1.5}]"]
TINY_KNODE = TINY_DATA + ["model.training.epochs=40", "model.training.batch_size=400",
                          "model.training.lr=0.03", "model.architecture.hidden=[16]"]
TINY_GP = TINY_DATA + ["model.n_points=30", "model.restarts=0"]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture
def dataset(cache):
    cfg = compose_cfg(overrides=["model=knode_extended", *TINY_DATA])
    return load_or_generate(cfg.model.data), instantiate(cfg.vehicle), instantiate(cfg.plant, _convert_="all")


def residual_error(model, trajs, vehicle, plant) -> float:
    x = np.vstack([t.x for t in trajs])
    u = np.vstack([t.u for t in trajs])
    true = plant.xdot(x, u)[:, 3:6] - nominal_xdot(x, u, vehicle)[:, 3:6]
    pred = model.xdot(x, u)[:, 3:6] - nominal_xdot(x, u, vehicle)[:, 3:6]
    return float(np.linalg.norm(pred - true) / np.linalg.norm(true))


def test_dataset_layout(dataset):
    ds, _, _ = dataset
    assert set(ds.frame.split) == {"train", "val"}
    assert ds.frame.groupby("traj_id").size().eq(1000).all()  # 2 s at 2 ms
    assert ds.sample_dt == pytest.approx(0.002)
    assert len(ds.content_hash) == 16


def test_knode_learns_the_drag(dataset):
    ds, vehicle, plant = dataset
    cfg = KNODETraining(epochs=40, lr=0.03, batch_size=400, val_every=5)
    res = train_knode(ds, vehicle, ["vx", "vy", "vz"], ["vx", "vy", "vz"], [16], "tanh", cfg, seed=0)
    assert res.best_val < 0.5 * res.history[0][2]  # still improving after the first check
    train_err = residual_error(res.model, ds.trajectories("train"), vehicle, plant)
    val_err = residual_error(res.model, ds.trajectories("val"), vehicle, plant)
    print(f"relative residual error: train {train_err:.3f}, val {val_err:.3f}")
    assert train_err < 0.15 and val_err < 0.3  # untrained (= nominal) is 1.0


def test_gp_mean_is_sklearn_mean_and_learns(dataset):
    ds, vehicle, plant = dataset
    gp, _, gpr = fit_gp(ds, vehicle, ["vx", "vy", "vz", "phi", "theta"], ["vx", "vy", "vz"],
                        30, 0, 0, hold_samples=25)
    rng = np.random.default_rng(0)
    z = rng.normal(size=(50, 5))
    ours = gp.normalised_residual(__import__("knode_bench.physics.ops", fromlist=["NUMPY"]).NUMPY, z)
    np.testing.assert_allclose(ours, gpr.predict(z).reshape(50, -1), rtol=1e-8, atol=1e-10)
    assert residual_error(gp, ds.trajectories("train"), vehicle, plant) < 0.1


def _models(dataset):
    ds, vehicle, _ = dataset
    knode = train_knode(ds, vehicle, ["vx", "vy", "vz", "phi"], ["vx", "vy", "vz"], [8, 4], "tanh",
                        KNODETraining(epochs=3, batch_size=500), seed=1).model
    gp = fit_gp(ds, vehicle, ["vx", "vy", "vz"], ["vx", "vy", "vz"], 20, 0, 0, 25)[0]
    return vehicle, knode, gp


def test_model_files_round_trip_in_every_backend(dataset, tmp_path):
    vehicle, knode, gp = _models(dataset)
    rng = np.random.default_rng(3)
    x = rng.normal(size=(200, 12)) * 0.5
    u = np.column_stack([rng.uniform(0.2, 0.4, 200), rng.normal(size=(200, 3)) * 1e-4])
    for model in (knode, gp):
        path = save_model(model, tmp_path / model.name, {"config_hash": "test"})
        loaded = load_model(path, vehicle)
        ref = model.xdot(x, u)
        np.testing.assert_array_equal(loaded.xdot(x, u), ref)
        got_t = loaded.xdot(torch.tensor(x), torch.tensor(u)).numpy()
        np.testing.assert_allclose(got_t, ref, rtol=1e-12, atol=1e-12)
        f = loaded.casadi_function()
        got_c = np.array(f.map(len(x))(x.T, u.T)).T
        np.testing.assert_allclose(got_c, ref, rtol=1e-10, atol=1e-12)


def test_torch_autograd_matches_the_casadi_jacobian(dataset):
    """Both learned models are differentiable in torch (no silent detour through numpy) and
    autograd's Jacobian of xdot equals CasADi's."""
    vehicle, knode, gp = _models(dataset)
    rng = np.random.default_rng(4)
    x0 = rng.normal(size=12) * 0.5
    u0 = np.array([0.3, 1e-4, -1e-4, 2e-5])
    for model in (knode, gp):
        jac_t = torch.autograd.functional.jacobian(
            lambda xu: model.xdot(xu[:12], xu[12:]), torch.tensor(np.r_[x0, u0]))
        xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
        expr = model.casadi_function()(xs, us)
        jac_c = ca.Function("j", [xs, us], [ca.jacobian(expr, ca.vertcat(xs, us))])(x0, u0)
        np.testing.assert_allclose(jac_t.numpy(), np.array(jac_c), rtol=1e-9, atol=1e-12,
                                   err_msg=model.name)


def test_bad_model_files_fail_clearly(dataset, tmp_path):
    vehicle, knode, gp = _models(dataset)
    path = save_model(knode, tmp_path / "k", {"config_hash": "t"})
    with pytest.raises(ModelFileError, match="holds a KNODEModel"):
        load_model(path, vehicle, expect_kind="GPModel")
    meta = json.loads(path.with_suffix(".json").read_text())
    meta["layout"]["state"] = meta["layout"]["state"][::-1]
    bad = tmp_path / "layout"
    bad.with_suffix(".json").write_text(json.dumps(meta))
    bad.with_suffix(".npz").write_bytes(path.read_bytes())
    with pytest.raises(ModelFileError, match="state layout"):
        load_model(bad, vehicle)
    trunc = tmp_path / "trunc"
    trunc.with_suffix(".json").write_text(path.with_suffix(".json").read_text())
    trunc.with_suffix(".npz").write_bytes(path.read_bytes()[:100])
    with pytest.raises(ModelFileError, match="cannot be read"):
        load_model(trunc, vehicle)
    with pytest.raises(ModelFileError, match="not found"):
        load_model(tmp_path / "nothing", vehicle)
    (tmp_path / "junk.json").write_text("{not json")
    (tmp_path / "junk.npz").write_bytes(b"")
    with pytest.raises(ModelFileError, match="not valid JSON"):
        load_model(tmp_path / "junk", vehicle)


@pytest.mark.parametrize("model,tiny", [("knode_extended", TINY_KNODE), ("gp", TINY_GP)])
def test_closed_loop_builds_then_reuses_the_model(cache, tmp_path, model, tiny, caplog):
    over = [f"model={model}", *tiny, "duration=0.5", "rrd=false", "progress=false"]
    with caplog.at_level("INFO"):
        a = run_closed_loop(compose_cfg(overrides=[f"output_dir={tmp_path / 'a'}", *over]))
    assert "is not built yet" in caplog.text
    assert len(list((cache / "models").glob("*.npz"))) == 1
    caplog.clear()
    with caplog.at_level("INFO"):
        b = run_closed_loop(compose_cfg(overrides=[f"output_dir={tmp_path / 'b'}", *over]))
    assert "is not built yet" not in caplog.text
    assert a["metrics"]["dtw_3d"] == b["metrics"]["dtw_3d"] and np.isfinite(a["metrics"]["dtw_3d"])
    assert a["metrics"]["failed_solves"] == 0
    # the flight against the model's training data (evaluation/envelope.py): a share
    assert 0.0 <= a["metrics"]["out_of_envelope"] <= 1.0
    assert a["metrics"]["out_of_envelope"] == b["metrics"]["out_of_envelope"]


def test_train_task_and_checkpoint_override(cache, tmp_path):
    res = run_train(compose_cfg("train", [f"output_dir={tmp_path / 't'}", "model=knode_extended",
                                          "progress=false", *TINY_KNODE]))
    out = tmp_path / "t"
    assert (out / "model.npz").exists() and (out / "model.json").exists()
    assert (out / "history.parquet").exists() and res["metrics"]["train_seconds"] > 0
    import pandas as pd

    cover = pd.read_parquet(out / "coverage.parquet")  # what the training flights cover
    assert set(cover.variable) == {"vx", "vy", "vz", "acc"} and set(cover.model) == {"knode_extended"}
    np.testing.assert_allclose(cover.groupby("variable").share.sum(), 1.0)
    ckpt = out / "model.npz"
    m = run_closed_loop(compose_cfg(overrides=[f"output_dir={tmp_path / 'c'}", "model=knode_extended",
                                               f"model.checkpoint={ckpt}", "duration=0.3",
                                               "rrd=false", "progress=false"]))
    assert np.isfinite(m["metrics"]["rmse"])


def test_generate_data_and_open_loop_tasks(cache, tmp_path):
    run_generate_data(compose_cfg("generate_data", [f"output_dir={tmp_path / 'd'}", "data.duration=1.0"]))
    assert (tmp_path / "d" / "data.parquet").exists() and (tmp_path / "d" / "data.json").exists()
    res = run_open_loop(compose_cfg("open_loop", [f"output_dir={tmp_path / 'o'}", "model=gp", *TINY_GP,
                                                  "duration=2.0"]))
    m = res["metrics"]
    assert m["nominal"]["dtw_3d_vs_nominal"] == 1.0
    assert "out_of_envelope" not in m["nominal"] and 0.0 <= m["gp"]["out_of_envelope"] <= 1.0
    assert m["gp"]["dtw_3d"] < m["nominal"]["dtw_3d"]


def test_a_regenerated_dataset_retrains_the_cached_model(cache, tmp_path, caplog):
    """A cached model trained on other dataset numbers (e.g. before a code change that
    regenerated the dataset) is rebuilt, never reused."""
    import json


    cfg = compose_cfg(overrides=["model=knode_extended", *TINY_KNODE])
    build(cfg, "model")
    (meta_path,) = (cache / "models").glob("*.json")
    meta = json.loads(meta_path.read_text())
    meta["dataset_hash"] = "0123456789abcdef"
    meta_path.write_text(json.dumps(meta))
    with caplog.at_level("INFO"):
        build(cfg, "model")
    assert "was trained on dataset content 0123456789abcdef" in caplog.text
    assert json.loads(meta_path.read_text())["dataset_hash"] != "0123456789abcdef"
