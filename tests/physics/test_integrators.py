"""RK4 is written once: exact order on a linear system, same answer in every backend."""

from __future__ import annotations

import pytest

import casadi as ca
import numpy as np
import torch
from scipy.linalg import expm

from knode_bench.integrators import rk4_rollout, rk4_step
from knode_bench.physics.dynamics import plant_xdot
from knode_bench.plants.sim import SimulatedPlant

pytestmark = pytest.mark.unit


def test_rk4_fourth_order_on_linear_system():
    A = np.array([[0.0, 1.0], [-4.0, -0.3]])
    f = lambda x, u: A @ x + u  # noqa: E731
    x0, u = np.array([1.0, 0.0]), np.zeros(2)
    errs = []
    for n in (10, 20):
        x = rk4_rollout(f, x0, [u] * n, 1.0 / n)[-1]
        errs.append(np.linalg.norm(x - expm(A) @ x0))
    assert 12 < errs[0] / errs[1] < 20  # ~2^4


def test_rk4_backends_agree(rng, vehicle, drag):
    x = rng.normal(size=(100, 12)) * 0.3
    u = np.column_stack([rng.uniform(0.2, 0.4, 100), rng.normal(size=(100, 3)) * 1e-5])
    f = lambda a, b: plant_xdot(a, b, vehicle, drag)  # noqa: E731
    ref = rk4_step(f, x, u, 0.05)
    got_t = rk4_step(f, torch.tensor(x), torch.tensor(u), 0.05).numpy()
    xs, us = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    F = ca.Function("F", [xs, us], [rk4_step(f, xs, us, 0.05)])
    got_c = np.array(F.map(100)(x.T, u.T)).T
    np.testing.assert_allclose(got_t, ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got_c, ref, rtol=1e-12, atol=1e-12)


def test_plant_rk45_matches_fine_rk4(vehicle, drag):
    plant = SimulatedPlant(vehicle, drag)
    x0 = np.zeros(12)
    x0[3:6] = [1.0, -0.5, 0.2]
    x0[6:9] = [0.1, -0.05, 0.3]
    u = np.array([0.31, 1e-6, -1e-6, 2e-7])
    seg = plant.advance(0.0, x0, u, 0.05)
    assert seg.x.shape == (25, 12) and np.allclose(np.diff(seg.t), 0.002)
    fine = rk4_rollout(lambda a, b: plant_xdot(a, b, vehicle, drag), x0, [u] * 500, 1e-4)[-1]
    np.testing.assert_allclose(seg.x[-1], fine, atol=1e-8)
