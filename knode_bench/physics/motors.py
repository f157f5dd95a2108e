"""First-order rotor dynamics, written once for numpy, CasADi and torch.

RotorPy's motor model (``rotorpy.vehicles.multirotor``): each rotor's speed follows its
command with a first-order lag,

    d omega / dt = (omega_cmd - omega) / tau_m          [rad/s^2]

and the rotor's thrust is k_thrust omega^2 (its drag torque k_drag omega^2), so the wrench
u = [thrust N, moments N*m] is :func:`~knode_bench.physics.quaternion.rotor_wrench` of the
*actual* speeds, not of the commanded ones.

With the command held over an interval of t seconds the lag has the exact solution

    omega(t) = omega_cmd + (omega(0) - omega_cmd) exp(-t / tau_m),

which is what :func:`lagged_speeds` evaluates: unlike an explicit Runge-Kutta step of the
lag (unstable for dt / tau_m > 2.78 with RK4), it is exact and stable for every dt and tau_m.
Speeds (..., 4) rad/s in the vehicle's rotor numbering (VehicleParams.rotor_layout).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from knode_bench.physics.ops import Array, Ops, ops_for
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.quaternion import rotor_wrench

__all__ = ["decay", "lagged_speeds", "motor_xdot", "rotor_wrench", "hover_speed",
           "speeds_for_wrench", "wrench_jacobian"]


def decay(t: Array, tau: float) -> Array:
    """exp(-t / tau) (1): the fraction of a speed error left after t s (tau s, > 0); t a
    number or a symbol/array of any backend."""
    if not tau > 0:
        raise ValueError(f"motor tau must be > 0 s, got {tau}")
    if isinstance(t, (int, float)):
        return math.exp(-float(t) / float(tau))
    return ops_for(t).exp(-t / float(tau))


def lagged_speeds(omega: Array, omega_cmd: Array, fraction: float) -> Array:
    """Rotor speeds (..., 4) rad/s after an interval with omega_cmd held, from omega:
    omega_cmd + (omega - omega_cmd) * fraction, fraction = :func:`decay` (interval, tau).
    Any backend (plain arithmetic)."""
    return omega_cmd + (omega - omega_cmd) * fraction


def motor_xdot(omega: Array, omega_cmd: Array, tau: float) -> Array:
    """d omega / dt (..., 4) rad/s^2 = (omega_cmd - omega) / tau (tau s): the lag as an ODE,
    for an adaptive integrator of the plant (the MPC uses :func:`lagged_speeds`)."""
    return (omega_cmd - omega) / float(tau)


def hover_speed(vehicle: VehicleParams) -> float:
    """The rotor speed (rad/s) at which four rotors balance gravity: sqrt(m g / (4 k))."""
    return float(np.sqrt(vehicle.hover_thrust / (4.0 * vehicle.k_thrust)))


def speeds_for_wrench(u: np.ndarray, vehicle: VehicleParams) -> np.ndarray:
    """Rotor speeds (..., 4) rad/s whose settled wrench is u (..., 4) [N, N*m]: forces
    F = A^-1 u (A = VehicleParams.mixing), omega = sqrt(F / k_thrust), clipped to the
    rotor limits (numpy; the inverse of :func:`rotor_wrench` inside the limits)."""
    forces = np.asarray(u, dtype=float) @ np.linalg.inv(vehicle.mixing).T
    omega = np.sqrt(np.clip(forces, 0.0, None) / vehicle.k_thrust)
    return np.clip(omega, vehicle.rotor_speed_min, vehicle.rotor_speed_max)


def wrench_jacobian(omega: np.ndarray, vehicle: VehicleParams) -> np.ndarray:
    """(4, 4) d u / d omega at speeds omega (4,) rad/s: A diag(2 k_thrust omega)."""
    return vehicle.mixing @ np.diag(2.0 * vehicle.k_thrust * np.asarray(omega, dtype=float))

