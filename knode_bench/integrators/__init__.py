"""Integrators written once: explicit RK4 works on numpy, torch and CasADi alike."""

from __future__ import annotations

import math
from typing import Callable

from knode_bench.physics.motors import decay, lagged_speeds
from knode_bench.physics.ops import Array

Dynamics = Callable[[Array, Array], Array]


def rk4_step(f: Dynamics, x: Array, u: Array, dt: float) -> Array:
    """One explicit fourth-order Runge-Kutta step with u held constant (zero-order hold).

    Args:
        f: continuous dynamics xdot = f(x, u).
        x: state (any backend, layout of f).
        u: input, held over the step.
        dt: step length, s.
    Returns:
        x(t + dt), same type and shape as x.
    """
    k1 = f(x, u)
    k2 = f(x + 0.5 * dt * k1, u)
    k3 = f(x + 0.5 * dt * k2, u)
    k4 = f(x + dt * k3, u)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4_rollout(f: Dynamics, x0: Array, inputs: Array, dt: float, substeps: int = 1) -> list:
    """States [x0, x1, ..., xK] from applying inputs[k] for dt each (substeps RK4 per step)."""
    states = [x0]
    h = dt / substeps
    for u in inputs:
        x = states[-1]
        for _ in range(substeps):
            x = rk4_step(f, x, u, h)
        states.append(x)
    return states


def lag_substeps(dt: float, tau: float, ratio: float = 1.0) -> int:
    """Sub-steps of a lagged step of dt s with motors of tau s: the fewest with
    dt / substeps <= ratio * tau (1 or more; ratio 1: the input's exp(-t / tau) sampled by
    RK4 to ~0.1 %)."""
    return max(1, int(math.ceil(float(dt) / (ratio * float(tau)) - 1e-9)))


def rk4_lagged_step(f: Dynamics, x: Array, omega: Array, omega_cmd: Array, dt: float,
                    tau: float, wrench: Callable[[Array], Array],
                    substeps: int = 1) -> tuple[Array, Array]:
    """One step of the rigid body driven through first-order rotors (physics.motors).

    The rotor speeds follow omega_cmd (held over the step) with their exact solution
    (no Runge-Kutta on the lag: exact and stable for any dt / tau); the rigid body is RK4
    with the wrench of those exact speeds at the stage times 0, h/2, h/2, h of each of
    ``substeps`` sub-steps h = dt / substeps (RK4 of the time-varying system
    xdot = f(x, u(t)), fourth order in h). The wrench changes on the scale of tau, so
    h <= tau keeps RK4's sampling of it accurate (:func:`lag_substeps`).

    Args:
        f: rigid-body dynamics xdot = f(x, u), u the wrench [N, N*m].
        x: rigid-body state (any backend).
        omega: rotor speeds at the start of the step, rad/s (4 components).
        omega_cmd: commanded rotor speeds, held, rad/s.
        dt: step length, s (> 0).
        tau: motor time constant, s (> 0).
        wrench: rotor speeds -> u (physics.motors.rotor_wrench of the vehicle).
        substeps: RK4 sub-steps of the rigid body (>= 1).
    Returns:
        (x(t + dt), omega(t + dt)).
    """
    h = dt / substeps
    for _ in range(substeps):
        w_half = lagged_speeds(omega, omega_cmd, decay(0.5 * h, tau))
        w_end = lagged_speeds(omega, omega_cmd, decay(h, tau))
        u0, u_half, u_end = wrench(omega), wrench(w_half), wrench(w_end)
        k1 = f(x, u0)
        k2 = f(x + 0.5 * h * k1, u_half)
        k3 = f(x + 0.5 * h * k2, u_half)
        k4 = f(x + h * k3, u_end)
        x, omega = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), w_end
    return x, omega
