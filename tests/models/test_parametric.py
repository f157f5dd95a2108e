"""A GP's numbers as a runtime input of the compiled open-loop step (models/parametric.py):
the same residual as with its numbers compiled in, one library per structure, not per
fitted GP. (The MPC keeps them compiled in: measured, its solve is ~37 % slower with them
at run time, because CasADi folds products of constants.)"""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench import codegen
from knode_bench.evaluation import rollout
from knode_bench.models.parametric import pack
from knode_bench.models.physical import NominalModel
from knode_bench.models.residual import GPModel, KNODEModel, ResidualSpec
from knode_bench.physics.params import VehicleParams

pytestmark = pytest.mark.unit

INPUTS = ("vx", "vy", "vz", "thrust")
OUTPUTS = ("vx", "vy", "vz")


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("KNODE_BENCH_CODE_CACHE", str(tmp_path / "code"))


def gp(seed: int, points: int = 6) -> GPModel:
    """A small fitted-looking GP (seeded numbers, no fit): 4 inputs, 3 outputs."""
    rng = np.random.default_rng(seed)
    k, m = len(INPUTS), len(OUTPUTS)
    spec = ResidualSpec(INPUTS, OUTPUTS, 0.1 * rng.normal(size=k), 0.5 + rng.random(k),
                        np.ones(m))
    return GPModel(VehicleParams(), spec, rng.normal(size=(points, k)),
                   0.1 * rng.normal(size=(points, m)), 0.5 + rng.random(k), 0.3 + rng.random(),
                   0.01 * rng.normal(size=m), 0.1 + 0.1 * rng.random(m))


def test_parametric_residual_is_the_residual_to_rounding(rng):
    """With its numbers as constants CasADi folds products of them (c1 * (c2 * z) ->
    (c1 * c2) * z), so the two forms agree to rounding, not to the last bit."""
    model = gp(1)
    par = model.parametric_residual()
    assert par is model.parametric_residual()  # built once per model
    np.testing.assert_array_equal(par.theta, pack(model.numbers()))
    _, residual = model.casadi_split()
    for _ in range(5):
        x, u = rng.normal(size=12), np.array([0.3, 1e-4, -1e-4, 0.0]) + 0.05 * rng.normal(size=4)
        np.testing.assert_allclose(np.asarray(par.fn(x, u, par.theta)),
                                   np.asarray(residual(x, u)), rtol=1e-13, atol=1e-16)
    assert NominalModel(VehicleParams()).parametric_residual() is None
    knode = KNODEModel(VehicleParams(), ResidualSpec(("vx",), ("vx",), np.zeros(1), np.ones(1),
                                                     np.ones(1)), [(np.ones((1, 1)), np.zeros(1))])
    assert knode.parametric_residual() is None  # its compiled form is the C kernel


def test_one_structure_one_name_other_structures_other_names():
    a, b = gp(1), gp(2)
    assert a.parametric_residual().name == b.parametric_residual().name
    assert not np.array_equal(a.parametric_residual().theta, b.parametric_residual().theta)
    assert gp(3, points=7).parametric_residual().name != a.parametric_residual().name


def test_gps_of_one_structure_share_one_open_loop_step(rng):
    a, b = gp(1), gp(2)
    step_a, step_b = rollout.stepper(a, 0.002, 5), rollout.stepper(b, 0.002, 5)
    assert len(list(codegen.cache_dir().glob("ol_rk4_*.so"))) == 1
    xs = rng.normal(size=(5, 12)) * 0.3
    us = np.array([0.3, 1e-4, -1e-4, 0.0]) + 0.01 * rng.normal(size=(5, 4))
    for model, step in ((a, step_a), (b, step_b)):
        from knode_bench.integrators import rk4_step

        ref = rk4_step(model.xdot, xs, us, 0.002)
        np.testing.assert_allclose(step(xs, us), ref, rtol=1e-12, atol=1e-14)
