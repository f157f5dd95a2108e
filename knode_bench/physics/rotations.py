"""Rotations for the Z-X-Y Euler convention of Mellinger & Kumar (2011), Eq. 4 of the paper.

R_B^W = Rz(psi) @ Rx(phi) @ Ry(theta) maps body-frame vectors to the world frame; with this
convention the body rates satisfy w = W(phi, theta) @ [phi_dot, theta_dot, psi_dot] with W
exactly as printed in Eq. 4, and dR/dt = R @ skew(w) (checked numerically in the tests).

Matrices are returned as nested 3x3 lists of components so that one definition serves
numpy, torch (both batched over leading axes) and CasADi.
"""

from __future__ import annotations

from knode_bench.physics.ops import Array, Ops

Mat3 = list  # 3x3 nested list of components
Vec3 = list  # 3 components


def rotation_body_to_world(ops: Ops, phi: Array, theta: Array, psi: Array) -> Mat3:
    """R_B^W for Euler angles (rad) in the Z-X-Y convention; rows of components."""
    cph, sph = ops.cos(phi), ops.sin(phi)
    cth, sth = ops.cos(theta), ops.sin(theta)
    cps, sps = ops.cos(psi), ops.sin(psi)
    return [
        [cps * cth - sph * sps * sth, -cph * sps, cps * sth + cth * sph * sps],
        [cth * sps + cps * sph * sth, cph * cps, sps * sth - cps * cth * sph],
        [-cph * sth, sph, cph * cth],
    ]


def euler_rate_map(ops: Ops, phi: Array, theta: Array) -> Mat3:
    """W(phi, theta) of Eq. 4: body rates w (rad/s) = W @ Euler rates (rad/s)."""
    cph, sph = ops.cos(phi), ops.sin(phi)
    cth, sth = ops.cos(theta), ops.sin(theta)
    zero = 0.0 * phi
    one = zero + 1.0
    return [[cth, zero, -cph * sth], [zero, one, sph], [sth, zero, cph * cth]]


def euler_rates(ops: Ops, phi: Array, theta: Array, omega: Vec3) -> Vec3:
    """Euler-angle rates (rad/s) from body rates w = [p, q, r] (rad/s): W^-1 @ w.

    Closed form of the inverse of Eq. 4 (det W = cos(phi); singular at phi = +-pi/2).
    """
    p, q, r = omega
    cph, sph = ops.cos(phi), ops.sin(phi)
    cth, sth = ops.cos(theta), ops.sin(theta)
    psi_dot = (cth * r - sth * p) / cph
    return [cth * p + sth * r, q - sph * psi_dot, psi_dot]


def matvec(m: Mat3, v: Vec3) -> Vec3:
    """m @ v for a 3x3 nested list and 3 components."""
    return [m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3)]


def matTvec(m: Mat3, v: Vec3) -> Vec3:
    """m.T @ v for a 3x3 nested list and 3 components."""
    return [m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2] for i in range(3)]


def cross(a: Vec3, b: Vec3) -> Vec3:
    """a x b for 3 components each."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
