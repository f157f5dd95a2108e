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

import hashlib
from typing import Optional

import casadi as ca
import numpy as np

from knode_bench.control.lagged_linearisation import lagged_linearisation
from knode_bench.control.ocp import OCP
from knode_bench.integrators import lag_substeps
from knode_bench.models.residual import ResidualKernel


def _rk4_chain(x, dt: float, stages):
    """x_next and its Jacobians by the chain rule through the four RK4 stages.

    ``stages[i](x_i) -> (k_i, dk_i/dx_i, dk_i/dF)`` evaluates stage i at its point x_i.
    """
    eye = ca.SX.eye(x.shape[0])
    k1, a1, b1 = stages[0](x)
    k2, a2, b2 = stages[1](x + 0.5 * dt * k1)
    k2x, k2u = ca.mtimes(a2, eye + 0.5 * dt * a1), ca.mtimes(a2, 0.5 * dt * b1) + b2
    k3, a3, b3 = stages[2](x + 0.5 * dt * k2)
    k3x, k3u = ca.mtimes(a3, eye + 0.5 * dt * k2x), ca.mtimes(a3, 0.5 * dt * k2u) + b3
    k4, a4, b4 = stages[3](x + dt * k3)
    k4x, k4u = ca.mtimes(a4, eye + dt * k3x), ca.mtimes(a4, dt * k3u) + b4
    x_next = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    jac_x = eye + dt / 6.0 * (a1 + 2 * k2x + 2 * k3x + k4x)
    jac_u = dt / 6.0 * (b1 + 2 * k2u + 2 * k3u + k4u)
    return x_next, jac_x, jac_u


def _with_jacobians(fn: ca.Function, name: str) -> ca.Function:
    x, u = ca.SX.sym("x", fn.size1_in(0)), ca.SX.sym("F", fn.size1_in(1))
    fx = fn(x, u)
    return ca.Function(name, [x, u], [fx, ca.jacobian(fx, x), ca.jacobian(fx, u)])


def rk4_linearisation(base: ca.Function, dt: float, residual: Optional[ca.Function] = None,
                      hold_residual_jacobian: bool = True) -> ca.Function:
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
    if residual is None or not hold_residual_jacobian:
        total = base if residual is None else ca.Function(
            "f", [x, u], [base(x, u) + residual(x, u)])
        jf = _with_jacobians(total, "f_jac")
        stages = [lambda xi: jf(xi, u)] * 4
    else:
        jb = _with_jacobians(base, "b_jac")
        _, rjx, rju = _with_jacobians(residual, "r_jac")(x, u)

        def held(xi):
            b, bjx, bju = jb(xi, u)
            return b + residual(xi, u), bjx + rjx, bju + rju
        stages = [held] * 4
    return ca.Function("rk4_lin", [x, u], list(_rk4_chain(x, dt, stages)))


def rk4_linearisation_kernel(base: ca.Function, dt: float, kernel: ResidualKernel,
                             mixing, core: tuple[ca.Function, ca.Function],
                             hold_residual_jacobian: bool) -> ca.Function:
    """The same step as :func:`rk4_linearisation`, with the residual's core (the MLP) in C.

    Returns (x, F, theta) -> (x_next, dx_next/dx, dx_next/dF), theta =
    ``kernel.parameters()``: the model's numbers (normalisation and weights) are an input,
    so the code depends on the residual's structure only. ``core`` = ((z, theta) -> y,
    (z, theta) -> (y, dy/dz)): the compiled kernel (``kernel.c_source``) as CasADi external
    functions, reading the weights from theta at ``kernel.core_offset``.
    The normalisation, the physics and the chain rule stay CasADi expressions (SX); only
    the network evaluations at the four stage points call the kernel, so the result equals
    :func:`rk4_linearisation` on the same model to rounding (tested).
    """
    val, jac = core
    nx, nf = base.size1_in(0), base.size1_in(1)
    m, k = len(kernel.out_idx), len(kernel.in_idx)
    x, F = ca.SX.sym("x", nx), ca.SX.sym("F", nf)
    th = ca.SX.sym("theta", kernel.n_parameters)  # [in_offset, in_scale, out_scale, core]
    in_offset, in_scale, out_scale = th[:k], th[k:2 * k], th[2 * k:2 * k + m]
    feats = ca.vertcat(x, ca.mtimes(ca.DM(mixing), F))
    z = (feats[list(kernel.in_idx)] - in_offset) / in_scale

    def scatter(v):  # v (m, ...) -> rows out_idx of an (nx, ...) matrix, times out_scale
        rows = [ca.SX.zeros(1, v.shape[1])] * nx
        for j, i in enumerate(kernel.out_idx):
            rows[i] = out_scale[j] * v[j, :]
        return ca.vertcat(*rows)

    ys = [ca.SX.sym(f"y{i}", m) for i in range(4)]
    n_jac = 1 if hold_residual_jacobian else 4
    js = [ca.SX.sym(f"J{i}", m, k) for i in range(n_jac)]
    zf = ca.Function("res_features", [x, F, th], [z])
    kf = ca.Function("stage_rate", [x, F, th, ys[0]], [base(x, F) + scatter(ys[0])])
    lin_res = scatter(ca.mtimes(js[0], z))  # linear in (x, F): its Jacobians are the chain rule
    rj = ca.Function("res_jac", [js[0], x, F, th],
                     [ca.jacobian(lin_res, x), ca.jacobian(lin_res, F)])
    jb = _with_jacobians(base, "b_jac")

    def stage(i):
        def f(xi):
            b, bjx, bju = jb(xi, F)
            rjx, rju = rj(js[min(i, n_jac - 1)], xi, F, th)
            return b + scatter(ys[i]), bjx + rjx, bju + rju
        return f
    assemble = ca.Function("rk4_assemble", [x, F, th, *ys, *js],
                           list(_rk4_chain(x, dt, [stage(i) for i in range(4)])))

    xm, Fm = ca.MX.sym("x", nx), ca.MX.sym("F", nf)
    # theta travels whole (an MX slice would copy the weights at every call)
    thm = ca.MX.sym("theta", kernel.n_parameters)
    y_vals, j_vals, xi = [], [], xm
    for i, c in enumerate((0.5, 0.5, 1.0, None)):
        if i < n_jac:
            y, J = jac(zf(xi, Fm, thm), thm)
            j_vals.append(J)
        else:
            y = val(zf(xi, Fm, thm), thm)
        y_vals.append(y)
        if c is not None:
            xi = xm + c * dt * kf(xi, Fm, thm, y)
    return ca.Function("rk4_lin", [xm, Fm, thm], list(assemble(xm, Fm, thm, *y_vals, *j_vals)))


def riccati_step_function(ocp: OCP, hold_residual_jacobian: bool,
                          core: Optional[tuple[ca.Function, ca.Function]] = None) -> ca.Function:
    """Function (w, p) -> (dw, lin_viol) for the RTI QP linearised at w; with ``core``,
    (w, p, theta) -> (dw, lin_viol), theta = ``ocp.residual_kernel.parameters()``.

    ``core``: the compiled kernel of ``ocp.residual_kernel`` (see
    :func:`rk4_linearisation_kernel`); None evaluates the residual as CasADi expressions.
    With the kernel the function (and its compiled library) is the same for every model
    of the residual's structure; the model's numbers are the theta input.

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
    kern = ocp.residual_kernel if core is not None else None
    theta = [] if kern is None else [ca.MX.sym("theta", kern.n_parameters)]
    tau = []  # the motor-aware OCP's tau (s): p's last entry, an input of the lagged step
    if ocp.motor_tau is not None:
        tau = [p[p.shape[0] - 1]]
        lin = lagged_linearisation(base, ocp.meta["vehicle"], ocp.dt,
                                   lag_substeps(ocp.dt, ocp.motor_tau), residual, kern, core,
                                   hold_residual_jacobian)
        lin = lin if kern is not None else lin.expand()  # no external call: scalar code
    elif kern is not None:
        lin = rk4_linearisation_kernel(base, ocp.dt, kern, ocp.mixing, core,
                                       hold_residual_jacobian)
    else:
        lin = rk4_linearisation(base, ocp.dt, residual, hold_residual_jacobian)
    # theta is the same at every stage: passed once (reduce_in), not repeated n times
    mapped = lin.map(n)
    x_next, A_all, B_all = mapped(X[:, :n], F, *tau, *theta)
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
    model = ocp.meta["model"] if kern is None else kern.name  # kernel: the structure's name
    name = (f"riccati_rti_{model}{'_motor' if ocp.motor_tau is not None else ''}"
            f"{'_held' if hold_residual_jacobian else ''}"
            f"{'_kernel' if kern is not None else ''}")
    return ca.Function(name, [w, p, *theta], [dw, viol])


def riccati_key(ocp: OCP, hold_residual_jacobian: bool, kernel: bool,
                literal_weights: bool = False) -> str:
    """sha256 (hex) of everything :func:`riccati_step_function` reads from ``ocp``: sizes,
    dt, Hessians, mixing, bounds, the cost and the CasADi physics/residual functions, or,
    with the compiled kernel (``kernel``), the kernel's structure name in place of the
    residual (its numbers are the runtime theta; with ``literal_weights``, their digest).
    Two OCPs with one key give the same function, so a process builds it once."""
    digest = hashlib.sha256()
    kern = ocp.residual_kernel if kernel else None
    head = (ocp.nx, ocp.nf, ocp.horizon, float(ocp.dt).hex(), bool(hold_residual_jacobian),
            ocp.meta.get("model"), None if kern is None else kern.name,
            ocp.motor_tau is not None)
    digest.update(repr(head).encode())
    for arr in (*ocp.hessians, ocp.mixing, ocp.lbw, ocp.ubw):
        a = np.ascontiguousarray(arr, dtype=float)
        digest.update(repr(a.shape).encode() + a.tobytes())
    base, residual = ocp.split
    fns = [ca.Function("cost", [ocp.w, ocp.p], [ocp.cost]), base]
    if kern is None and residual is not None:
        fns.append(residual)
    if ocp.motor_tau is not None:  # the lagged step: its sub-steps and the rotors' wrench
        # (tau is an input of the step: one function for every tau of the same sub-steps)
        vehicle = ocp.meta["vehicle"]
        digest.update(repr(("lagged", lag_substeps(ocp.dt, ocp.motor_tau), vehicle.k_thrust,
                            vehicle.mixing.tobytes())).encode())
    for fn in fns:
        digest.update(fn.serialize().encode())
    if kern is not None and literal_weights:
        digest.update(kern.core.parameters_digest().encode())
    return digest.hexdigest()

