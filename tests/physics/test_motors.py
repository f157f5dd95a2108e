"""First-order rotors (physics.motors) and the lagged RK4 step: golden values, backends agree."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

from knode_bench.integrators import lag_substeps, rk4_lagged_step, rk4_step
from knode_bench.physics import layout
from knode_bench.physics.dynamics import nominal_xdot
from knode_bench.physics.motors import (decay, hover_speed, lagged_speeds, motor_xdot,
                                        rotor_wrench, speeds_for_wrench, wrench_jacobian)
from knode_bench.physics.ops import CASADI, NUMPY, torch_ops
from knode_bench.physics.params import VehicleParams

pytestmark = pytest.mark.unit
V = VehicleParams()


def f_np(x, u):
    return nominal_xdot(x, u, V)


def start():
    x = np.zeros(layout.NX)
    x[layout.VEL] = [0.3, -0.2, 0.1]
    x[layout.EULER] = [0.1, -0.05, 0.3]
    x[layout.OMEGA] = [0.5, -0.4, 0.2]
    w_h = hover_speed(V)
    return x, w_h * np.array([0.9, 1.05, 1.0, 0.97]), w_h * np.array([1.1, 0.95, 1.02, 1.0])


@pytest.mark.golden
def test_golden_exact_lag():
    """At dt / tau = 5 (tau = 10 ms, the MPC's 50 ms step) the speed error is exp(-5) of itself:
    RK4 on the lag would multiply it by 1 - 5 + 12.5 - 20.83 + 26.04 = 13.7 (unstable)."""
    assert decay(0.05, 0.01) == pytest.approx(math.exp(-5.0), rel=1e-15)
    w = lagged_speeds(np.full(4, 1000.0), np.full(4, 2000.0), decay(0.05, 0.01))
    np.testing.assert_allclose(w, 2000.0 - 1000.0 * math.exp(-5.0), rtol=1e-15)
    rk4 = rk4_step(lambda wi, c: motor_xdot(wi, c, 0.01), np.full(4, -1000.0), np.zeros(4), 0.05)
    assert abs(rk4[0] / -1000.0) > 13.0  # the step the MPC does not take
    with pytest.raises(ValueError):
        decay(0.05, 0.0)


@pytest.mark.golden
@pytest.mark.parametrize("tau", [0.01, 0.03, 0.072])
def test_golden_lagged_step_matches_the_ode(tau):
    """One 50 ms lagged step against RK45 at tight tolerance on the 16-state ODE: the speeds
    exact, the rigid body to RK4's accuracy (the wrench of the exact speeds at its stages,
    sub-steps no longer than tau: 5, 2 and 1 of them here). One un-divided step at tau = 10
    ms samples the wrench's exp(-t / tau) too coarsely: 100x the error."""
    x, w, cmd = start()
    dt = 0.05
    m = lag_substeps(dt, tau)
    assert m == {0.01: 5, 0.03: 2, 0.072: 1}[tau]
    xn, wn = rk4_lagged_step(f_np, x, w, cmd, dt, tau, lambda s: rotor_wrench(s, V), m)

    def rhs(_t, s):
        return np.concatenate([f_np(s[:12], rotor_wrench(s[12:], V)), motor_xdot(s[12:], cmd, tau)])
    ref = solve_ivp(rhs, (0.0, dt), np.concatenate([x, w]), rtol=1e-12, atol=1e-12).y[:, -1]
    np.testing.assert_allclose(wn, ref[12:], rtol=1e-9)
    np.testing.assert_allclose(xn, ref[:12], atol=5e-4)
    if tau == 0.01:
        coarse, _ = rk4_lagged_step(f_np, x, w, cmd, dt, tau, lambda s: rotor_wrench(s, V))
        assert np.abs(coarse - ref[:12]).max() > 100 * np.abs(xn - ref[:12]).max()
    # a step of the lag alone is exact whatever its length: two halves = one whole
    w_half = lagged_speeds(w, cmd, decay(dt / 2, tau))
    np.testing.assert_allclose(lagged_speeds(w_half, cmd, decay(dt / 2, tau)), wn, rtol=1e-13)


def test_backends_agree():
    x, w, cmd = start()
    dt, tau = 0.05, 0.03
    ref = rk4_lagged_step(f_np, x, w, cmd, dt, tau, lambda s: rotor_wrench(s, V, NUMPY))
    xs, ws, cs = ca.SX.sym("x", 12), ca.SX.sym("w", 4), ca.SX.sym("c", 4)
    sym = rk4_lagged_step(lambda a, b: nominal_xdot(a, b, V), xs, ws, cs, dt, tau,
                          lambda s: rotor_wrench(s, V, CASADI))
    fn = ca.Function("s", [xs, ws, cs], list(sym))
    out = [np.asarray(o).ravel() for o in fn(x, w, cmd)]
    tx, tw, tc = (torch.tensor(a, dtype=torch.float64) for a in (x, w, cmd))
    tout = rk4_lagged_step(lambda a, b: nominal_xdot(a, b, V), tx, tw, tc, dt, tau,
                           lambda s: rotor_wrench(s, V, torch_ops()))
    for a, b, c in zip(ref, out, tout):
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(c.numpy(), a, rtol=1e-12, atol=1e-14)
    # a symbolic step length (the MPC's delay prediction) gives the same numbers
    h = ca.SX.sym("h")
    sym_h = rk4_lagged_step(lambda a, b: nominal_xdot(a, b, V), xs, ws, cs, h, tau,
                            lambda s: rotor_wrench(s, V, CASADI))
    fh = ca.Function("sh", [xs, ws, cs, h], list(sym_h))
    np.testing.assert_allclose(np.asarray(fh(x, w, cmd, dt)[0]).ravel(), ref[0], rtol=1e-12)


def test_settled_wrench_inverts_and_linearises():
    w = np.array([1500.0, 1800.0, 2000.0, 1700.0])
    np.testing.assert_allclose(speeds_for_wrench(rotor_wrench(w, V), V), w, rtol=1e-12)
    w_h = hover_speed(V)
    np.testing.assert_allclose(rotor_wrench(np.full(4, w_h), V), V.hover_input, atol=1e-15)
    jac = wrench_jacobian(w, V)
    eps = 1e-3
    num = np.column_stack([(rotor_wrench(w + eps * e, V) - rotor_wrench(w - eps * e, V)) / (2 * eps)
                           for e in np.eye(4)])
    np.testing.assert_allclose(jac, num, rtol=1e-7, atol=1e-16)
    # beyond the limits the speeds clip
    assert speeds_for_wrench(np.array([10.0, 0, 0, 0]), V).max() == V.rotor_speed_max
