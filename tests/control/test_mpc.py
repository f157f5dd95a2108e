"""MPC: golden steps, Riccati QP == general QP, bounds, RTI vs exact, failure fallback."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import NLPSolver, RTISolver, SolveOutcome
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models import NominalModel
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.trajectories import Circle

pytestmark = pytest.mark.unit

# First three inputs [N, N*m] of nominal RTI-MPC (default weights, N=20, dt=0.05) flying the
# default drag plant from hover at the start of a 4 m circle at 1 m/s. Recorded once from
# this implementation and cross-checked against the general QP (qrqp) path and ipopt.
GOLDEN_U = np.array([
    [2.942555632769e-01, -4.636043624292e-05, 5.261689199503e-07, 1.044154127614e-08],
    [2.943057633078e-01, 3.635580957669e-06, -2.508744267053e-07, -1.112847262193e-08],
    [2.943547263354e-01, 3.416252816293e-06, -2.275721553736e-07, 1.464838600570e-09],
])


def short_flight(solver, duration=0.15, x0=None, plant_drag=DragParams()):
    v = VehicleParams()
    mpc = MPC(NominalModel(v), v, solver)
    return fly(SimulatedPlant(v, plant_drag), mpc, Circle(4.0, 1.0), duration, x0=x0), mpc


@pytest.mark.golden
def test_golden_first_steps():
    flight, _ = short_flight(RTISolver())
    np.testing.assert_allclose(flight.u, GOLDEN_U, rtol=1e-6, atol=1e-12)
    assert flight.success.all() and (flight.iterations == 1).all()


def test_riccati_equals_general_qp_and_vm_equals_compiled():
    a, _ = short_flight(RTISolver(riccati=True))
    b, _ = short_flight(RTISolver(riccati=False))
    c, _ = short_flight(RTISolver(jit=False))
    np.testing.assert_allclose(a.u, b.u, rtol=1e-8, atol=1e-13)
    np.testing.assert_allclose(a.u, c.u, rtol=1e-8, atol=1e-13)


def test_exact_nlp_close_to_rti():
    a, _ = short_flight(RTISolver())
    b, _ = short_flight(NLPSolver())
    np.testing.assert_allclose(b.u[:, 0], a.u[:, 0], rtol=1e-4)
    assert b.success.all()


def test_rotor_limits_hold_when_active():
    """Start 1.5 m below the reference: the motors saturate and the general QP takes over."""
    x0 = np.zeros(12)
    x0[:3] = [4.0, 0.0, -0.5]
    flight, mpc = short_flight(RTISolver(), duration=1.0, x0=x0)
    v = VehicleParams()
    forces = np.linalg.solve(v.mixing, flight.u.T).T
    assert forces.max() <= v.motor_force_max + 1e-9 and forces.min() >= v.motor_force_min - 1e-9
    assert forces.max() > 0.99 * v.motor_force_max  # a bound was active
    assert mpc.solver.qp_fallbacks > 0 and flight.success.all()


class FlakySolver(RTISolver):
    """Fails every other solve, as a diverging solver would."""

    def __init__(self):
        super().__init__(jit=False)
        self.calls = 0

    def solve(self, w0, p, lam_g0):
        self.calls += 1
        if self.calls % 2 == 0:
            return SolveOutcome(w=np.full_like(w0, np.nan), lam_g=None, success=False,
                                status="synthetic_failure", iterations=0)
        return super().solve(w0, p, lam_g0)


def test_failed_solve_applies_shifted_plan_and_is_counted():
    flight, mpc = short_flight(FlakySolver(), duration=0.5)
    assert mpc.failures == 5 and flight.fallback.sum() == 5
    assert np.all(np.isfinite(flight.u)) and np.all(np.isfinite(flight.x))
    assert "synthetic_failure" in set(flight.status)


def test_bad_horizon():
    v = VehicleParams()
    with pytest.raises(ValueError, match="mpc.horizon"):
        MPC(NominalModel(v), v, RTISolver(jit=False), horizon=0)


def test_tilt_bound_is_respected():
    v = VehicleParams()
    mpc = MPC(NominalModel(v), v, RTISolver(), tilt_max_deg=8.0)
    flight = fly(SimulatedPlant(v, DragParams()), mpc, Circle(2.0, 1.75), 3.0)
    roll_pitch = np.degrees(np.abs(flight.x[:, 6:8]))
    assert flight.success.all()
    assert roll_pitch.max() < 8.0 + 0.3  # bounds hold on the plan; the drag plant overshoots a little
    free = fly(SimulatedPlant(v, DragParams()), MPC(NominalModel(v), v, RTISolver()),
               Circle(2.0, 1.75), 3.0)
    assert np.degrees(np.abs(free.x[:, 6:8])).max() > 9.0


def test_divergence_is_recorded_not_raised():
    v = VehicleParams()
    mpc = MPC(NominalModel(v), v, RTISolver())
    x0 = np.zeros(12)
    x0[:3] = [40.0, 0.0, 1.0]  # far outside the divergence radius
    flight = fly(SimulatedPlant(v, DragParams()), mpc, Circle(4.0, 1.0), 1.0, x0=x0)
    assert flight.diverged and len(flight.t) == 1


def test_chain_rule_rk4_jacobians_equal_ad():
    import casadi as ca

    from knode_bench.control.ocp import CostWeights, build_ocp
    from knode_bench.control.riccati import rk4_linearisation

    v = VehicleParams()
    ocp = build_ocp(NominalModel(v), v, 3, 0.05, CostWeights())
    xs, fs = ca.SX.sym("x", 12), ca.SX.sym("F", 4)
    xn = ocp.stage_step(xs, fs)
    ad = ca.Function("ad", [xs, fs], [xn, ca.jacobian(xn, xs), ca.jacobian(xn, fs)])
    ours = rk4_linearisation(ocp.continuous, ocp.dt)  # exact chain rule == AD
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = rng.normal(size=12) * 0.3
        F = rng.uniform(0.05, 0.1, 4)
        for a, b in zip(ad(x, F), ours(x, F)):
            np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-10, atol=1e-12)


def test_riccati_memo_keys_cover_the_ocp():
    """Two MPCs share a built Riccati step only when every number it is built from agrees."""
    from knode_bench.control.ocp import CostWeights, build_ocp
    from knode_bench.control.riccati import riccati_key

    v = VehicleParams()

    def ocp(model=None, horizon=20, dt=0.05, weights=CostWeights(), tilt=None):
        return build_ocp(model or NominalModel(v), v, horizon, dt, weights, tilt)

    base = ocp()
    assert riccati_key(base, True, False) == riccati_key(ocp(NominalModel(VehicleParams())),
                                                         True, False)
    variants = [ocp(horizon=19), ocp(dt=0.04), ocp(tilt=30.0),
                ocp(weights=CostWeights(terminal_scale=2.0)),
                ocp(weights=CostWeights(thrust=11.0)),
                ocp(NominalModel(VehicleParams(mass=0.035)))]
    keys = {riccati_key(o, True, False) for o in variants}
    assert len(keys) == len(variants) and riccati_key(base, True, False) not in keys
    assert riccati_key(base, False, False) != riccati_key(base, True, False)


@pytest.mark.unit
def test_subnormals_flushed_inside_the_block_only():
    """The solver's compiled calls run with subnormals flushed to zero (a GP far from its
    data underflows, and x86 arithmetic on subnormals is ~100x slower); the CPU's mode is
    restored after the block, so nothing else (numpy, torch) sees a change."""
    import platform

    import numpy as np

    from knode_bench.codegen import can_compile, subnormals_flushed

    if not can_compile() or platform.machine() not in ("x86_64", "AMD64", "i386", "i686"):
        pytest.skip("flush-to-zero is set on x86 with a C compiler only")
    tiny = np.array([1e-310, 3e-300])
    with subnormals_flushed():
        inside = tiny * 1.0
    assert inside[0] == 0.0 and inside[1] == 3e-300  # a normal number is untouched
    assert (tiny * 1.0)[0] == 1e-310  # restored
    with pytest.raises(ZeroDivisionError):
        with subnormals_flushed():
            1 / 0
    assert (tiny * 1.0)[0] == 1e-310  # restored after an exception too
