"""The motor-aware OCP's step and its Jacobians by the chain rule, for the Riccati RTI.

One step of :func:`knode_bench.integrators.rk4_lagged_step`: ``substeps`` RK4 sub-steps of
the rigid body, each stage driven by the wrench of the rotors' exact speeds
omega_i = cmd + (omega - cmd) a_i (a_i = exp(-c_i h / tau), c_i = 0, 1/2, 1/2, 1), so every
stage's rate depends on the sub-step's start (x, omega) and the command. Its Jacobians are
assembled stage by stage (as :func:`knode_bench.control.riccati.rk4_linearisation` does for
the 12-state step) instead of differentiating the whole step: the model is evaluated at the
stage points and differentiated there, never pushed through the step as one expression.

``tau`` (s) is an input of the function, not a constant of its code: one compiled library
serves every motor time constant with the same number of sub-steps. A learned residual is
either CasADi code (``residual``) or the compiled MLP kernel of
:mod:`knode_bench.models.mlp_kernel` with its numbers as the runtime input theta
(``kernel``): one library per architecture, as for the 12-state MPC. With ``hold`` the
residual's Jacobian is taken once per sub-step, at its start (the physics stays exact at
every stage, and the step's value is always exact).
"""

from __future__ import annotations

from typing import Optional

import casadi as ca

from knode_bench.models.residual import ResidualKernel
from knode_bench.physics.params import VehicleParams

NR = 4  # rotors
C_STAGE = (0.0, 0.5, 0.5, 1.0)  # RK4 stage times, fractions of a sub-step


def _sx_jacobians(fn: ca.Function, name: str) -> ca.Function:
    x, u = ca.SX.sym("x", fn.size1_in(0)), ca.SX.sym("u", fn.size1_in(1))
    out = fn(x, u)
    return ca.Function(name, [x, u], [out, ca.jacobian(out, x), ca.jacobian(out, u)])


def _wrench(vehicle: VehicleParams) -> ca.Function:
    """omega (4,) rad/s -> (u (4,) [N, N*m], du/domega (4, 4)): mixing of k omega^2."""
    w = ca.SX.sym("w", NR)
    u = ca.mtimes(ca.DM(vehicle.mixing), vehicle.k_thrust * w * w)
    return ca.Function("rotor_wrench", [w], [u, ca.jacobian(u, w)])


def _kernel_parts(kernel: ResidualKernel, nx: int, nu: int):
    """SX helpers of the kernel residual: features z(x, u, theta); the rate (nx,) of core
    outputs y; its Jacobians (nx, nx), (nx, nu) from the core's dy/dz (linear in (x, u))."""
    m, k = len(kernel.out_idx), len(kernel.in_idx)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
    th = ca.SX.sym("theta", kernel.n_parameters)
    in_offset, in_scale, out_scale = th[:k], th[k:2 * k], th[2 * k:2 * k + m]
    z = (ca.vertcat(x, u)[list(kernel.in_idx)] - in_offset) / in_scale

    def scatter(v):
        rows = [ca.SX.zeros(1, v.shape[1])] * nx
        for j, i in enumerate(kernel.out_idx):
            rows[i] = out_scale[j] * v[j, :]
        return ca.vertcat(*rows)

    y, jz = ca.SX.sym("y", m), ca.SX.sym("J", m, k)
    lin = scatter(ca.mtimes(jz, z))
    return (ca.Function("res_features", [x, u, th], [z]),
            ca.Function("res_rate", [y, th], [scatter(y)]),
            ca.Function("res_jac", [jz, x, u, th], [ca.jacobian(lin, x), ca.jacobian(lin, u)]))


def lagged_linearisation(base: ca.Function, vehicle: VehicleParams, dt: float, substeps: int,
                         residual: Optional[ca.Function] = None,
                         kernel: Optional[ResidualKernel] = None,
                         core: Optional[tuple[ca.Function, ca.Function]] = None,
                         hold: bool = True) -> ca.Function:
    """(xa (16,), F (4,), tau[, theta]) -> (xa_next, dxa_next/dxa (16, 16), dxa_next/dF
    (16, 4)) of one lagged step of base (+ residual, or + the kernel's residual with theta).

    ``base``, ``residual``: (x (12,), u (4,)) -> xdot (12,), u the wrench [N, N*m];
    ``core``: the kernel's compiled (val, jac) external functions (solvers.RTISolver).
    Equals automatic differentiation of the step (to rounding; without ``hold``).
    """
    nx, nu = base.size1_in(0), base.size1_in(1)
    xa, F, tau = ca.MX.sym("xa", nx + NR), ca.MX.sym("F", NR), ca.MX.sym("tau")
    theta = [] if kernel is None else [ca.MX.sym("theta", kernel.n_parameters)]
    jb, wrench = _sx_jacobians(base, "b_jac"), _wrench(vehicle)
    if kernel is not None:
        feats, rate, rjac = _kernel_parts(kernel, nx, nu)
        val, jac = core
    elif residual is not None:
        jr = _sx_jacobians(residual, "r_jac")
    eye = ca.DM.eye(nx)
    h = dt / substeps
    x, w = xa[:nx], xa[nx:]
    A_tot, B_tot = ca.DM.eye(nx + NR), ca.DM.zeros(nx + NR, NR)
    for _ in range(substeps):
        fr = [1.0] + [ca.exp(-c * h / tau) for c in C_STAGE[1:]]  # a_i at the stage times
        ws = [w] + [F + (w - F) * a for a in fr[1:]]
        us, dus = zip(*(wrench(wi) for wi in ws))
        held = None  # the residual's Jacobians at the sub-step's start (hold)

        def rate_at(i, xi):
            """k_i, dk_i/dx_i (nx, nx), dk_i/du_i (nx, nu) at stage i's point xi."""
            nonlocal held
            b, bx, bu = jb(xi, us[i])
            if kernel is None and residual is None:
                return b, bx, bu
            if kernel is not None:
                z = feats(xi, us[i], *theta)
                if i == 0 or not hold:
                    y, jz = jac(z, *theta)
                    rx, ru = rjac(jz, xi, us[i], *theta)
                    held = (rx, ru) if hold else None
                else:
                    y = val(z, *theta)
                    rx, ru = held
                return b + rate(y, *theta), bx + rx, bu + ru
            r, rx, ru = jr(xi, us[i])
            if hold:
                if i == 0:
                    held = (rx, ru)
                rx, ru = held
            return b + r, bx + rx, bu + ru

        # the chain rule through the four stages, q = [omega (start), F]: dk_i/dq =
        # dk_i/dx_i dx_i/dq + dk_i/du_i du_i/domega_i [a_i I, (1 - a_i) I]
        ks, kx, kq, xi = [], [], [], x
        for i, c in enumerate(C_STAGE):
            if i > 0:
                xi = x + c * h * ks[-1]
            k, dkx, dku = rate_at(i, xi)
            dw_dq = ca.horzcat(fr[i] * ca.DM.eye(NR), (1 - fr[i]) * ca.DM.eye(NR))
            through_u = ca.mtimes([dku, dus[i], dw_dq])
            if i == 0:
                kx.append(dkx)
                kq.append(through_u)
            else:
                kx.append(ca.mtimes(dkx, eye + c * h * kx[-1]))
                kq.append(ca.mtimes(dkx, c * h * kq[-1]) + through_u)
            ks.append(k)
        x_next = x + h / 6.0 * (ks[0] + 2 * ks[1] + 2 * ks[2] + ks[3])
        jx = eye + h / 6.0 * (kx[0] + 2 * kx[1] + 2 * kx[2] + kx[3])
        jq = h / 6.0 * (kq[0] + 2 * kq[1] + 2 * kq[2] + kq[3])
        a = fr[3]
        step_state = ca.vertcat(ca.horzcat(jx, jq[:, :NR]),
                                ca.horzcat(ca.DM.zeros(NR, nx), a * ca.DM.eye(NR)))
        step_cmd = ca.vertcat(jq[:, NR:], (1 - a) * ca.DM.eye(NR))
        A_tot = ca.mtimes(step_state, A_tot)
        B_tot = ca.mtimes(step_state, B_tot) + step_cmd
        x, w = x_next, ws[3]
    return ca.Function("lagged_lin", [xa, F, tau, *theta], [ca.vertcat(x, w), A_tot, B_tot])

