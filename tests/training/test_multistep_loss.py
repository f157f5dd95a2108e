"""The multi-step loss: H = 1 is the paper's one-step loss; its windows and rollouts; and
the real-flights training data (repeats filled, the quaternion layout)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from knode_bench.models.physical import QuaternionNominalModel
from knode_bench.physics.layout import QUATERNION_LAYOUT
from knode_bench.training.data import Trajectory
from knode_bench.training.knode import OneStepLoss
from knode_bench.training.multistep_loss import MultiStepLoss
from knode_bench.plants.nanodrone import fill_repeats
from tests.plants.test_nanodrone import brushless

pytestmark = pytest.mark.unit


def _traj(rng, n=60) -> Trajectory:
    x = rng.normal(size=(n, 13))
    x[:, 6:10] /= np.linalg.norm(x[:, 6:10], axis=1, keepdims=True)
    return Trajectory("f", "train", np.nan, np.nan, np.arange(n) * 0.01, x,
                      rng.normal(size=(n, 4)) * [0.4, 1e-3, 1e-3, 1e-4])


def test_horizon_one_is_the_one_step_loss(rng):
    t = _traj(rng)
    model = QuaternionNominalModel(brushless())
    step = lambda x, u: x + 0.01 * model.xdot(x, u)  # noqa: E731  (any step will do)
    scale = torch.ones(1, 1, 13, dtype=torch.float64)
    one, _ = OneStepLoss().samples([t])
    multi, _ = MultiStepLoss(horizon=1).samples([t])
    as_t = lambda d: {k: torch.as_tensor(v)[None] for k, v in d.items()}  # noqa: E731
    a = OneStepLoss().value(step, as_t(one), scale)
    b = MultiStepLoss(horizon=1).value(step, as_t(multi), scale)
    assert torch.allclose(a, b, rtol=1e-13, atol=0)


def test_windows_and_rollout(rng):
    t = _traj(rng, n=30)
    loss = MultiStepLoss(horizon=5, stride=2)
    s, dt = loss.samples([t])
    assert dt == pytest.approx(0.01) and s["x"].shape == (13, 13)
    assert s["u"].shape == (13, 5, 4) and s["y"].shape == (13, 5, 13)
    assert np.array_equal(s["y"][3, 4], t.x[3 * 2 + 5]) and np.array_equal(s["u"][3, 0], t.u[6])
    x, u, y = loss.pairs(s)
    assert np.array_equal(y, t.x[np.arange(0, 25, 2) + 1])
    # a perfect step scores zero on windows of its own rollout
    model = QuaternionNominalModel(brushless())
    step = lambda x, u: x + 0.01 * model.xdot(x, u)  # noqa: E731
    xs = [t.x[0]]
    for k in range(20):
        xs.append(step(xs[-1], t.u[k]))
    own = Trajectory("g", "train", np.nan, np.nan, t.t[:21], np.array(xs), t.u[:21])
    s, _ = MultiStepLoss(horizon=4).samples([own])
    batch = {k: torch.as_tensor(v)[None] for k, v in s.items()}
    assert float(MultiStepLoss(horizon=4).value(step, batch, torch.ones(1, 1, 13,
                                                dtype=torch.float64))) < 1e-20
    with pytest.raises(ValueError, match="data_fraction=0.5 is invalid"):
        loss.samples([t], fraction=0.5)


def test_repeated_rows_are_interpolated():
    x = np.zeros((6, 13))
    x[:, 0] = [0.0, 1.0, 1.0, 3.0, 4.0, 4.0]
    x[:, 9] = 1.0
    rep = np.array([False, False, True, False, False, True])
    out = fill_repeats(x, rep)
    assert np.allclose(out[:, 0], [0, 1, 2, 3, 4, 4]) and np.allclose(out[:, 9], 1.0)


def test_quaternion_model_layout():
    m = QuaternionNominalModel(brushless(), hold_rates=True)
    assert m.layout == QUATERNION_LAYOUT and m.layout.nx == 13
    x = np.zeros(13)
    x[9], x[10] = 1.0, 0.3
    assert m.xdot(x, np.array([0.3, 1e-3, 0, 0]))[10] == 0.0  # rates held
