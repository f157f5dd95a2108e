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

import casadi as ca

from knode_bench.control.ocp import OCP
from knode_bench.physics import layout


def riccati_step_function(ocp: OCP) -> ca.Function:
    """Function (w, p) -> (dw, lin_viol) for the RTI QP linearised at w.

    Outputs: dw (equality-constrained QP step), viol (max violation of the simple bounds
    (rotor limits, tilt) by w + dw; <= 0 means dw solves the full QP).
    """
    nx, nu, n = layout.NX, layout.NU, ocp.horizon
    w, p = ocp.w, ocp.p
    qx, rf, pn = (ca.DM(h) for h in ocp.hessians)
    grad = ca.gradient(ocp.cost, w)
    body = ca.reshape(w[: n * (nx + nu)], nx + nu, n)
    X = ca.horzcat(body[:nx, :], w[n * (nx + nu):])
    F = body[nx:, :]
    gbody = ca.reshape(grad[: n * (nx + nu)], nx + nu, n)
    gq, gr, gN = gbody[:nx, :], gbody[nx:, :], grad[n * (nx + nu):]
    x_next = ocp.stage_step(X[:, :n], F)
    xs, fs = ca.SX.sym("x", nx), ca.SX.sym("F", nu)
    xn = ocp.stage_step(xs, fs)
    lin = ca.Function("lin", [xs, fs], [ca.jacobian(xn, xs), ca.jacobian(xn, fs)]).map(n)
    A_all, B_all = lin(X[:, :n], F)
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
    name = f"riccati_rti_{ocp.meta['model']}"
    return ca.Function(name, [w, p], [dw, viol])
