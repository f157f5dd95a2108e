"""Structure-exploiting solve of the real-time-iteration QP by a Riccati recursion.

For the linearised multiple-shooting QP (in increments dx_k, dF_k around the guess)
    min  sum_k 1/2 [dx;dF]' diag(Qk, Rk) [dx;dF] + q_k' dx + r_k' dF + terminal
    s.t. dx_{k+1} = A_k dx_k + B_k dF_k + c_k,   dx_0 = x(k) - xbar_0
the backward Riccati recursion and a forward sweep give the exact minimiser in
O(N nx^3). Bounds (rotor limits, tilt) are not handled here: the caller checks the
result against them and falls back to a general QP solver when one is active, so the
answer is always the exact QP solution.
"""

from __future__ import annotations

from typing import Optional

import casadi as ca

from knode_bench.control.ocp import OCP


def rk4_linearisation(base: ca.Function, dt: float, residual: Optional[ca.Function] = None,
                      hold_residual_jacobian: bool = False) -> ca.Function:
    """(x, F) -> (x_next, dx_next/dx, dx_next/dF) of one RK4 step of base + residual.

    The step's Jacobians are assembled by the chain rule from each stage's Jacobian of f
    (differentiating the whole RK4 expression instead pushes every seed through all four
    model evaluations: 118k instructions per step with the KNODE MLP, 44k this way). With
    ``hold_residual_jacobian`` the learned residual's Jacobian is taken once, at the start
    of the step, and held over the four stages (the physics part stays exact at every stage
    and x_next is always exact): an inexact-Jacobian real-time iteration that halves the
    cost again. Without it the values equal automatic differentiation of the step.
    """
    nx, nu = base.size1_in(0), base.size1_in(1)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("F", nu)
    fx = base(x, u) if residual is None else base(x, u) + residual(x, u)
    jf = ca.Function("f_jac", [x, u], [fx, ca.jacobian(fx, x), ca.jacobian(fx, u)])
    if residual is not None and hold_residual_jacobian:
        bx = base(x, u)
        jb = ca.Function("b_jac", [x, u], [bx, ca.jacobian(bx, x), ca.jacobian(bx, u)])
        rx = residual(x, u)
        _, rjx, rju = ca.Function("r_jac", [x, u], [rx, ca.jacobian(rx, x), ca.jacobian(rx, u)])(x, u)

        def stage(xi):
            b, bjx, bju = jb(xi, u)
            return b + residual(xi, u), bjx + rjx, bju + rju
    else:
        def stage(xi):
            return jf(xi, u)
    eye = ca.SX.eye(nx)
    k1, a1, b1 = stage(x)
    k2, a2, b2 = stage(x + 0.5 * dt * k1)
    k2x, k2u = ca.mtimes(a2, eye + 0.5 * dt * a1), ca.mtimes(a2, 0.5 * dt * b1) + b2
    k3, a3, b3 = stage(x + 0.5 * dt * k2)
    k3x, k3u = ca.mtimes(a3, eye + 0.5 * dt * k2x), ca.mtimes(a3, 0.5 * dt * k2u) + b3
    k4, a4, b4 = stage(x + dt * k3)
    k4x, k4u = ca.mtimes(a4, eye + dt * k3x), ca.mtimes(a4, dt * k3u) + b4
    x_next = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    jac_x = eye + dt / 6.0 * (a1 + 2 * k2x + 2 * k3x + k4x)
    jac_u = dt / 6.0 * (b1 + 2 * k2u + 2 * k3u + k4u)
    return ca.Function("rk4_lin", [x, u], [x_next, jac_x, jac_u])


def riccati_step_function(ocp: OCP, hold_residual_jacobian: bool = False) -> ca.Function:
    """Function (w, p) -> (dw, lin_viol) for the RTI QP linearised at w.

    Outputs: dw (equality-constrained QP step), viol (max violation of the simple bounds
    (rotor limits, tilt) by w + dw; <= 0 means dw solves the full QP).
    """
    nx, nu, n = ocp.nx, ocp.nf, ocp.horizon
    w, p = ocp.w, ocp.p
    qx, rf, pn = (ca.DM(h) for h in ocp.hessians)
    grad = ca.gradient(ocp.cost, w)
    body = ca.reshape(w[: n * (nx + nu)], nx + nu, n)
    X = ca.horzcat(body[:nx, :], w[n * (nx + nu):])
    F = body[nx:, :]
    gbody = ca.reshape(grad[: n * (nx + nu)], nx + nu, n)
    gq, gr, gN = gbody[:nx, :], gbody[nx:, :], grad[n * (nx + nu):]
    base, residual = ocp.split
    lin = rk4_linearisation(base, ocp.dt, residual, hold_residual_jacobian)
    x_next, A_all, B_all = lin.map(n)(X[:, :n], F)
    c = x_next - X[:, 1:]

    Pk, pk = pn, gN
    gains = [None] * n
    for k in reversed(range(n)):
        A = A_all[:, k * nx:(k + 1) * nx]
        B = B_all[:, k * nu:(k + 1) * nu]
        PB = ca.mtimes(Pk, B)
        Huu = rf + ca.mtimes(B.T, PB)
        Hux = ca.mtimes(PB.T, A)
        s = ca.mtimes(Pk, c[:, k]) + pk
        hu = gr[:, k] + ca.mtimes(B.T, s)
        Huu_inv = ca.inv(Huu)
        K = -ca.mtimes(Huu_inv, Hux)
        kk = -ca.mtimes(Huu_inv, hu)
        gains[k] = (K, kk, A, B)
        Pk = qx + ca.mtimes([A.T, Pk, A]) + ca.mtimes(Hux.T, K)
        Pk = 0.5 * (Pk + Pk.T)
        pk = gq[:, k] + ca.mtimes(A.T, s) + ca.mtimes(Hux.T, kk)

    dx = p[:nx] - X[:, 0]
    parts = []
    for k in range(n):
        K, kk, A, B = gains[k]
        du = ca.mtimes(K, dx) + kk
        parts += [dx, du]
        dx = ca.mtimes(A, dx) + ca.mtimes(B, du) + c[:, k]
    parts.append(dx)
    dw = ca.vertcat(*parts)
    w_new = w + dw
    viol = ca.mmax(ca.fmax(ocp.lbw - w_new, w_new - ocp.ubw))
    name = f"riccati_rti_{ocp.meta['model']}{'_held' if hold_residual_jacobian else ''}"
    return ca.Function(name, [w, p], [dw, viol])
