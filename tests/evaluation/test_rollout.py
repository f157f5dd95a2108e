"""The compiled open-loop step equals the numpy RK4 step of every kind of model."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.codegen import can_compile
from knode_bench.evaluation.open_loop import predict_recorded
from knode_bench.evaluation.rollout import stepper
from knode_bench.integrators import rk4_step
from knode_bench.models import NominalModel
from knode_bench.physics.params import VehicleParams
from tests.models.test_golden_learned import gp, knode

pytestmark = [pytest.mark.skipif(not can_compile(), reason="needs a C compiler"),
              pytest.mark.unit]


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))


MODELS = {"nominal": lambda: NominalModel(VehicleParams()), "knode (C kernel)": knode, "gp": gp}


@pytest.mark.parametrize("name", list(MODELS))
def test_compiled_step_equals_numpy(name, rng):
    model = MODELS[name]()
    x = 0.3 * rng.normal(size=(7, 12))
    u = np.column_stack([rng.uniform(0.25, 0.35, 7), 1e-5 * rng.normal(size=(7, 3))])
    fast = stepper(model, 0.002, 7)
    np.testing.assert_allclose(fast(x, u), rk4_step(model.xdot, x, u, 0.002),
                               rtol=1e-12, atol=1e-13)


def test_predictions_equal_numpy_on_a_recorded_flight(rng):
    """Window-by-window prediction of a 3 s synthetic log (last window partial)."""
    model = knode()
    t = 0.002 * np.arange(1501)
    x = np.zeros((1501, 12))
    x[:, 0], x[:, 3] = np.sin(t), np.cos(t)
    x[:, 2] = 1.0
    u = np.column_stack([np.full(1501, 0.2943), 1e-6 * rng.normal(size=(1501, 3))])
    a = predict_recorded(model, t, x, u, 0.4, compiled=True)
    b = predict_recorded(model, t, x, u, 0.4, compiled=False)
    assert a.x_pred.shape == b.x_pred.shape == (1501, 12)
    np.testing.assert_allclose(a.x_pred, b.x_pred, rtol=1e-12, atol=1e-12)
