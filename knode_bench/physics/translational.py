"""Translational model of the cascade (paper Sec. IV-A, physical experiments).

The MPC commands a world-frame acceleration a (m/s^2, gravity excluded); the geometric
controller and the attitude/thrust loop on board realise it. Nominally the vehicle is a
double integrator: rdot = v, vdot = a. Written once for every backend (numpy/torch/CasADi).
"""

from __future__ import annotations

from typing import Optional

from knode_bench.physics import layout
from knode_bench.physics.ops import Array, Ops, ops_for


def translational_xdot(x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
    """Nominal cascade dynamics.

    Args:
        x: state (..., 6) [m, m/s]: position, velocity (world frame).
        u: acceleration command (..., 3) [m/s^2], world frame, gravity excluded.
    Returns:
        xdot (..., 6) [m/s, m/s^2].
    """
    ops = ops or ops_for(x)
    lay = layout.TRANSLATIONAL_LAYOUT
    xs, us = ops.split(x, lay.nx), ops.split(u, lay.nu)
    return ops.stack(list(xs[layout.T_VEL]) + list(us[layout.ACC_CMD]))
