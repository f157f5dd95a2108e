"""The compiled RK45 is scipy's RK45: same steps, same samples, on single segments and on
full closed-loop flights."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from knode_bench.codegen import can_compile
from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.integrators import rk45
from knode_bench.models import NominalModel
from knode_bench.physics.dynamics import plant_xdot
from knode_bench.physics.ops import MATH
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.plants.sim import compiled_integrator
from knode_bench.trajectories import Lemniscate

pytestmark = [pytest.mark.skipif(not can_compile(), reason="needs a C compiler"),
              pytest.mark.unit]


def test_linear_system_same_steps_as_scipy():
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 1)
    fn = ca.Function("rk45_test_oscillator", [x, u], [ca.vertcat(x[1], -4 * x[0] - 0.3 * x[1] + u)])
    solver = rk45.load(fn)
    t_eval = np.linspace(0.1, 3.0, 30)
    got = solver.solve(0.0, np.array([1.0, 0.0]), np.array([0.5]), t_eval, 1e-8, 1e-10)
    ref = solve_ivp(lambda _t, y: np.array([y[1], -4 * y[0] - 0.3 * y[1] + 0.5]), (0.0, 3.0),
                    [1.0, 0.0], method="RK45", t_eval=t_eval, rtol=1e-8, atol=1e-10)
    assert solver.n_rhs == ref.nfev  # the same accepted and rejected steps
    np.testing.assert_allclose(got, ref.y.T, rtol=0, atol=1e-13)


def test_plant_segment_equals_solve_ivp(rng):
    vehicle, drag = VehicleParams(), DragParams()
    solver = compiled_integrator(vehicle, drag)
    for _ in range(20):
        x0 = np.concatenate([rng.normal(size=3), rng.normal(size=3), 0.3 * rng.normal(size=3),
                             rng.normal(size=3)])
        u = np.array([0.3, 1e-5, -1e-5, 1e-6]) * rng.uniform(0.5, 1.5, 4)
        t_eval = 0.002 * np.arange(1, 26) + 1.234
        got = solver.solve(1.234, x0, u, t_eval, 1e-8, 1e-10)
        ref = solve_ivp(lambda _t, y: plant_xdot(y, u, vehicle, drag, MATH), (1.234, t_eval[-1]),
                        x0, method="RK45", t_eval=t_eval, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(got, ref.y.T, rtol=1e-13, atol=1e-13)


def test_errors_are_clear():
    solver = compiled_integrator(VehicleParams(), DragParams())
    with pytest.raises(ValueError, match=r"y0 must be \(12,\)"):
        solver.solve(0.0, np.zeros(11), np.zeros(4), np.array([0.002]), 1e-8, 1e-10)


@pytest.mark.parametrize("drag", [DragParams(), None], ids=["drag", "no_drag"])
def test_full_flight_equals_solve_ivp(drag):
    """A 20 s closed-loop flight (nominal RTI-MPC, 5 m lemniscate at 1.5 m/s): the compiled
    plant and solve_ivp fly the same path (max position difference <= 1e-6 m)."""
    vehicle = VehicleParams()
    flights = {}
    for integrator in ("compiled", "scipy"):
        mpc = MPC(NominalModel(vehicle), vehicle, RTISolver())
        plant = SimulatedPlant(vehicle, drag, integrator=integrator)
        flights[integrator] = fly(plant, mpc, Lemniscate(5.0, 1.5), 20.0)
    a, b = flights["compiled"], flights["scipy"]
    assert not a.diverged and a.x_dense.shape == b.x_dense.shape == (10_001, 12)
    np.testing.assert_array_equal(a.t_dense, b.t_dense)
    assert np.abs(a.x_dense[:, :3] - b.x_dense[:, :3]).max() <= 1e-6
    np.testing.assert_allclose(a.u, b.u, rtol=1e-6, atol=1e-12)
