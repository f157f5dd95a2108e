"""The quadrotor equations of motion, written once (paper Eqs. 1-4 and Sec. IV-A drag).

Every function takes ``x`` of shape (..., 12) and ``u`` of shape (..., 4) (numpy/torch) or
CasADi columns (12, 1) and (4, 1); the backend is picked from the argument types unless an
``ops`` namespace is given. Returns have the same layout as ``x`` (state derivative).
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from knode_bench.physics import layout
from knode_bench.physics.ops import Array, Ops, ops_for
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.physics.rotations import (cross, euler_rates, matTvec, matvec,
                                           rotation_body_to_world)


def _parts(ops: Ops, x: Array, u: Array) -> tuple[list, list]:
    return ops.split(x, layout.NX), ops.split(u, layout.NU)


def nominal_xdot(x: Array, u: Array, vehicle: VehicleParams,
                 ops: Optional[Ops] = None) -> Array:
    """Nominal rigid-body dynamics f(x, u) (Eq. 5): no aerodynamic drag.

    Args:
        x: state (..., 12) [m, m/s, rad, rad/s].
        u: input (..., 4) [N, N*m].
        vehicle: mass, inertia and gravity.
    Returns:
        xdot (..., 12) [m/s, m/s^2, rad/s, rad/s^2].
    """
    ops = ops or ops_for(x)
    xs, us = _parts(ops, x, u)
    vel = xs[layout.VEL]
    phi, theta, psi = xs[layout.EULER]
    omega = xs[layout.OMEGA]
    thrust = us[layout.THRUST]
    moments = us[layout.MOMENTS]

    rot = rotation_body_to_world(ops, phi, theta, psi)
    # Eq. 1: m * rddot = [0, 0, -m g] + R @ [0, 0, u1]
    acc = [rot[i][2] * thrust / vehicle.mass for i in range(3)]
    acc[2] = acc[2] - vehicle.gravity
    # Eq. 4 inverted: Euler rates from body rates
    eul_dot = euler_rates(ops, phi, theta, omega)
    # Eq. 2: J wdot = u2 - w x (J w)
    inertia = (vehicle.Jxx, vehicle.Jyy, vehicle.Jzz)
    j_omega = [inertia[i] * omega[i] for i in range(3)]
    gyro = cross(omega, j_omega)
    omega_dot = [(moments[i] - gyro[i]) / inertia[i] for i in range(3)]
    return ops.stack(list(vel) + acc + eul_dot + omega_dot)


def drag_acceleration(x: Array, vehicle: VehicleParams, drag: DragParams,
                      ops: Optional[Ops] = None) -> Array:
    """World-frame drag acceleration (..., 3) in m/s^2 (paper Sec. IV-A).

    The body-frame velocity is v_B = (R_B^W)^T (rdot - wind) (the paper writes R_B^W rdot,
    in still air; the transpose is the one that maps world to body). D^B = D_rotor^B + D_fuselage^B with
    D_fuselage^B = -C_D sign(v_B) v_B^2 / m = -C_D v_B |v_B| / m, and is rotated back to the
    world frame.
    """
    ops = ops or ops_for(x)
    xs = ops.split(x, layout.NX)
    phi, theta, psi = xs[layout.EULER]
    rot = rotation_body_to_world(ops, phi, theta, psi)
    vel = xs[layout.VEL]
    if drag.has_wind:  # the air's velocity (world frame); still air: the velocity itself
        vel = [vel[i] - drag.wind[i] for i in range(3)]
    v_body = matTvec(rot, vel)
    d_body = [-drag.fuselage_cd * v * ops.abs(v) / vehicle.mass for v in v_body]
    if drag.rotor_form == "linear":
        rotor = [-drag.rotor_k * v_body[0] / vehicle.mass,
                 -drag.rotor_k * v_body[1] / vehicle.mass, 0.0]
    else:
        rotor = [drag.rotor_cd, drag.rotor_cd, 0.0]
    d_body = [d_body[i] + rotor[i] for i in range(3)]
    return ops.stack(matvec(rot, d_body))


def plant_xdot(x: Array, u: Array, vehicle: VehicleParams, drag: Optional[DragParams],
               ops: Optional[Ops] = None, *,
               mismatch: Optional[RotationalMismatch] = None) -> Array:
    """True dynamics: nominal plus drag in the translational part (Sec. IV-A), and with
    ``mismatch`` (#16) the true vehicle's inertia and the commanded input as its motors and
    centre of mass turn it into thrust and moments (u_true = M u: RotationalMismatch)."""
    ops = ops or ops_for(x)
    if mismatch is not None and not mismatch.identity:
        u = ops.linear(u, mismatch.input_map(vehicle), np.zeros(layout.NU))
        vehicle = mismatch.true_vehicle(vehicle)
    xdot = nominal_xdot(x, u, vehicle, ops)
    if drag is None:
        return xdot
    parts = ops.split(xdot, layout.NX)
    d = ops.split(drag_acceleration(x, vehicle, drag, ops), 3)
    parts[layout.VEL] = [parts[layout.VEL][i] + d[i] for i in range(3)]
    return ops.stack(parts)
