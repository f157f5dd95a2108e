"""Rigid-body dynamics with a unit quaternion attitude, written once for every backend.

The 12-D Z-X-Y Euler state of :mod:`knode_bench.physics.dynamics` is singular at roll
+-pi/2, and its Euler rates grow as 1 / cos(roll): about 6x at the 1.4 rad that real
aggressive flights reach. Models of real flights integrate this 13-D state instead:

    x = [x, y, z (m), vx, vy, vz (m/s, world), qx, qy, qz, qw (1, body to world, scalar
         last), p, q, r (rad/s, body)]

and u = [thrust (N), mx, my, mz (N*m)] as elsewhere (:func:`rotor_wrench` makes it from
rotor speeds). Same component style as the Euler physics: numpy/torch batched over leading
axes, CasADi columns.
"""

from __future__ import annotations

from typing import Optional

from knode_bench.physics.layout import POS, Q_OMEGA as OMEGA, Q_QUAT as QUAT, VEL
from knode_bench.physics.ops import Array, Ops, ops_for
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.rotations import Mat3, Vec3, cross

NXQ = 13  # state size: position 3, velocity 3, quaternion 4, body rates 3 (QUATERNION_LAYOUT)


def quat_to_rotation(qx: Array, qy: Array, qz: Array, qw: Array) -> Mat3:
    """R_B^W of a unit quaternion (scalar last), rows of components."""
    return [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]


def quat_rates(q: Vec3, omega: Vec3) -> list:
    """dq/dt = q (x) [omega, 0] / 2 for body rates omega (rad/s); q = [qx, qy, qz, qw]."""
    qx, qy, qz, qw = q
    p, r_q, r = omega
    return [0.5 * (qw * p - qz * r_q + qy * r),
            0.5 * (qz * p + qw * r_q - qx * r),
            0.5 * (-qy * p + qx * r_q + qw * r),
            0.5 * (-qx * p - qy * r_q - qz * r)]


def quat_xdot(x: Array, u: Array, vehicle: VehicleParams, ops: Optional[Ops] = None,
              hold_rates: bool = False) -> Array:
    """Nominal rigid-body dynamics on the quaternion state.

    Args:
        x: state (..., 13) [m, m/s, 1, rad/s]; u: input (..., 4) [N, N*m].
        vehicle: mass, inertia, gravity.
        hold_rates: body rates held at their value (their derivative zero): the benchmark's
            "rates held" physics, attitude integrated from the held rates.
    Returns:
        xdot (..., 13) [m/s, m/s^2, 1/s, rad/s^2].
    """
    ops = ops or ops_for(x)
    xs, us = ops.split(x, NXQ), ops.split(u, 4)
    q, omega = xs[QUAT], xs[OMEGA]
    rot = quat_to_rotation(*q)
    acc = [rot[i][2] * us[0] / vehicle.mass for i in range(3)]
    acc[2] = acc[2] - vehicle.gravity
    if hold_rates:
        omega_dot = [0.0 * w for w in omega]
    else:
        inertia = (vehicle.Jxx, vehicle.Jyy, vehicle.Jzz)
        gyro = cross(omega, [inertia[i] * omega[i] for i in range(3)])
        omega_dot = [(us[1 + i] - gyro[i]) / inertia[i] for i in range(3)]
    return ops.stack(list(xs[VEL]) + acc + quat_rates(q, omega) + omega_dot)


def normalised(x: Array, ops: Optional[Ops] = None) -> Array:
    """x with its quaternion scaled to unit norm (after an integration step)."""
    ops = ops or ops_for(x)
    xs = ops.split(x, NXQ)
    n = ops.sqrt(sum(c * c for c in xs[QUAT]))
    return ops.stack(xs[:6] + [c / n for c in xs[QUAT]] + xs[OMEGA])


def rotor_wrench(omega: Array, vehicle: VehicleParams, ops: Optional[Ops] = None) -> Array:
    """u = [thrust (N), mx, my, mz (N*m)] of rotor speeds (..., 4) [rad/s], in the vehicle's
    rotor numbering: the mixing matrix (VehicleParams.mixing) of the forces k_thrust w^2."""
    ops = ops or ops_for(omega)
    w = ops.split(omega, 4)
    forces = [vehicle.k_thrust * wi * wi for wi in w]
    mix = vehicle.mixing
    return ops.stack([sum(float(mix[j, i]) * forces[i] for i in range(4)) for j in range(4)])
