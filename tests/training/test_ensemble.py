"""Seeds trained together as one vectorised ensemble equal their lone trainings.

Training is float64. The tolerance held here is 1e-12 absolute on every weight, bias and
normalisation number and on the best validation loss; on this project's machines the two
agree bit for bit (each member's arithmetic is its own: per-member products and reductions,
and Adam is elementwise).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from knode_bench.experiments.train import run_train
from knode_bench.training.knode import KNODETraining, train_knode, train_knode_ensemble
from tests.conftest import compose_cfg
from tests.training.test_learned import TINY_DATA, cache, dataset  # noqa: F401  (fixtures)

pytestmark = pytest.mark.integration

TOL = 1e-12  # absolute, on every trained number (float64)
TINY = TINY_DATA


def _same(a, b) -> None:
    for (Wa, ba), (Wb, bb) in zip(a.model.layers, b.model.layers):
        np.testing.assert_allclose(Wa, Wb, rtol=0, atol=TOL)
        np.testing.assert_allclose(ba, bb, rtol=0, atol=TOL)
    for key in ("in_offset", "in_scale", "out_scale"):
        np.testing.assert_allclose(getattr(a.model.spec, key), getattr(b.model.spec, key),
                                   rtol=0, atol=TOL)
    assert abs(a.best_val - b.best_val) <= TOL
    assert [h[0] for h in a.history] == [h[0] for h in b.history]
    np.testing.assert_allclose(np.array(a.history)[:, 1:], np.array(b.history)[:, 1:],
                               rtol=0, atol=TOL)


@pytest.mark.parametrize("fraction, subsample", [(1.0, "strided"), (0.5, "random")])
def test_member_equals_its_lone_training(dataset, fraction, subsample):
    """Each seed of an ensemble equals train_knode with that seed alone, also where every
    member draws its own data (a random fraction: its own normalisation and loss scale)."""
    ds, vehicle, _ = dataset
    cfg = KNODETraining(epochs=6, lr=0.03, batch_size=300, val_every=2)
    args = (ds, vehicle, ["vx", "vy", "vz", "phi"], ["vx", "vy", "vz"], [16, 8], "tanh", cfg)
    together = train_knode_ensemble(*args, seeds=[2, 0, 1], fraction=fraction,
                                    subsample=subsample)
    for member, seed in zip(together, (2, 0, 1)):
        _same(member, train_knode(*args, seed=seed, fraction=fraction, subsample=subsample))
    # the members differ from each other (their own seeds), so the check above has teeth
    assert not np.allclose(together[0].model.layers[0][0], together[1].model.layers[0][0])


def test_train_task_seeds_together_match_alone(cache, tmp_path, monkeypatch):
    """tasks.train seeds=[0,1]: one job, one cache entry per seed; tasks.train seed=1 alone
    (a fresh cache) writes the same model file."""
    tiny = TINY + ["model.training.epochs=3", "model.architecture.hidden=[8]"]
    both = run_train(compose_cfg("train", ["model=knode_extended", "seeds=[0,1]",
                                           f"output_dir={tmp_path / 'both'}", "progress=false",
                                           *tiny]))
    assert sorted(p.name for p in (tmp_path / "both").glob("model_seed*.npz")) == [
        "model_seed0.npz", "model_seed1.npz"]
    rows = __import__("pandas").read_parquet(tmp_path / "both" / "metrics.parquet")
    assert set(rows["seed"]) == {0, 1} and both["metrics"]["train_seconds"] > 0
    models = sorted((cache / "models").glob("knode_extended_*.json"))
    assert len(models) == 2  # each member its own entry
    assert {json.loads(p.read_text())["seed"] for p in models} == {0, 1}
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "alone_cache"))
    run_train(compose_cfg("train", ["model=knode_extended", "seed=1",
                                    f"output_dir={tmp_path / 'alone'}", "progress=false", *tiny]))
    a, b = np.load(tmp_path / "both" / "model_seed1.npz"), np.load(tmp_path / "alone" / "model.npz")
    assert set(a.files) == set(b.files)
    for key in a.files:
        np.testing.assert_allclose(a[key], b[key], rtol=0, atol=TOL)


def test_a_study_job_trains_its_siblings_and_keeps_its_identity(cache):
    """train_together (a study key): a closed-loop job whose KNODE is not built trains the
    listed seeds with it, each under its own cache entry, and the key is in no hash (the
    run id stays)."""
    from knode_bench.experiments.common import build_model
    from knode_bench.records.provenance import config_hash

    tiny = ["model=knode_extended", *TINY, "model.training.epochs=2",
            "model.architecture.hidden=[8]", "seed=1"]
    cfg = compose_cfg("closed_loop", [*tiny, "train_together=[0,1,2]"])
    assert config_hash(cfg) == config_hash(compose_cfg("closed_loop", tiny))
    model = build_model(cfg)
    metas = [json.loads(p.read_text()) for p in (cache / "models").glob("knode_extended_*.json")]
    assert sorted(m["seed"] for m in metas) == [0, 1, 2]
    assert all(m["trained_with"] == [1, 0, 2] for m in metas)
    assert model.name == "knode_extended"
