"""Golden values of the learned models: their dynamics at a fixed state and the first
KNODE-MPC and GP-MPC steps (fixed, seeded weights: no training), recorded once from this
implementation; the compiled-C and CasADi residual paths give the same steps."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models.residual import GPModel, KNODEModel, ResidualSpec
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.trajectories import Circle

pytestmark = pytest.mark.golden

X = np.array([0.3, -0.2, 1.0, 0.8, -0.5, 0.1, 0.05, -0.03, 0.2, 0.1, -0.2, 0.05])
U = np.array([0.30, 1e-4, -2e-4, 5e-5])  # N, N*m
NOMINAL_TAIL = [0.098455228365, -0.202651062172, 0.053043342073, 7.003216783217,
                -13.980909090909, 1.730103806228]  # Euler rates, body accelerations
GOLDEN = {
    "knode": {
        "xdot": [0.8, -0.5, 0.1, -0.144636552977, -0.551451891279, 0.221457316449,
                 *NOMINAL_TAIL],
        "u": [[2.932454460714e-01, -3.693381354615e-05, 3.380253146264e-06, -4.667922292624e-08],
              [2.939403910777e-01, -2.216001670798e-06, -2.038604965737e-06, -8.672905064695e-09],
              [2.942953720530e-01, -4.631821976385e-07, -1.425682356939e-06, 1.209967658445e-08]],
    },
    "gp": {
        "xdot": [0.8, -0.5, 0.1, -0.188178070217, -0.571747208406, 0.171719450248,
                 *NOMINAL_TAIL],
        "u": [[2.943581911788e-01, -5.300974437168e-05, 2.442846369071e-06, -3.259349880226e-08],
              [2.943546245366e-01, 7.658186728433e-06, -1.422889669217e-06, -1.699766349525e-08],
              [2.943819333690e-01, 6.074221607071e-06, -1.010287537106e-06, 9.417068912642e-09]],
    },
}


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))


def knode() -> KNODEModel:
    rng = np.random.default_rng(7)
    spec = ResidualSpec(("vx", "vy", "vz"), ("vx", "vy", "vz"), np.zeros(3), np.full(3, 0.5),
                        np.full(3, 0.3))
    dims = [3, 8, 3]
    layers = [(0.5 * rng.normal(size=(o, i)) / np.sqrt(i), 0.1 * rng.normal(size=o))
              for i, o in zip(dims[:-1], dims[1:])]
    return KNODEModel(VehicleParams(), spec, layers)


def gp() -> GPModel:
    rng = np.random.default_rng(11)
    spec = ResidualSpec(("vx", "vy", "vz"), ("vx", "vy", "vz"), np.zeros(3), np.full(3, 0.5),
                        np.ones(3))
    return GPModel(VehicleParams(), spec, rng.normal(size=(6, 3)), 0.1 * rng.normal(size=(6, 3)),
                   np.ones(3), 0.5, np.array([0.01, -0.02, 0.0]), np.array([0.2, 0.2, 0.05]))


MODELS = {"knode": knode, "gp": gp}


@pytest.mark.parametrize("name", MODELS)
def test_golden_learned_dynamics(name):
    np.testing.assert_allclose(MODELS[name]().xdot(X, U), GOLDEN[name]["xdot"], rtol=1e-10,
                               atol=1e-12)


@pytest.mark.parametrize("compiled", [True, False], ids=["generated C", "CasADi"])
@pytest.mark.parametrize("name", MODELS)
def test_golden_learned_mpc_first_steps(name, compiled):
    """First three inputs of the learned model's RTI-MPC (default weights, N=20, dt=0.05)
    from hover at the start of a 4 m circle at 1 m/s on the default drag plant."""
    v = VehicleParams()
    mpc = MPC(MODELS[name](), v, RTISolver(compiled_residual=compiled))
    flight = fly(SimulatedPlant(v, DragParams()), mpc, Circle(4.0, 1.0), 0.15)
    np.testing.assert_allclose(flight.u, GOLDEN[name]["u"], rtol=1e-6, atol=1e-12)
    assert flight.success.all()
