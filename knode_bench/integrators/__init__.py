"""Integrators written once: explicit RK4 works on numpy, torch and CasADi alike."""

from __future__ import annotations

from typing import Callable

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
