"""One RK4 step of a model for a batch of states, compiled: the open-loop predictions' hot loop.

The open-loop protocol integrates every window of a recorded flight at once, one RK4 step per
2 ms sample (~500 steps per model and flight). In numpy each step is four batched model
evaluations of a few dozen small-array operations: the interpreter's overhead, not the
arithmetic, is the cost (~2 s per job). Here the same step (:func:`knode_bench.integrators.rk4_step`
on the model's CasADi form) is mapped over the batch, compiled and called natively:

* a model with a C kernel (KNODE) uses it with its weights as a runtime input, so one library
  serves every model of an architecture (as the MPC's Riccati step);
* a model whose residual is written against its fitted numbers (the GP,
  models/parametric.py) takes them as a runtime input too: one library per structure;
* any other model (nominal, oracle) compiles its own CasADi expression (its numbers are
  constants in the code: one library per model content, built once per machine).

The values equal the numpy step to rounding (tested). Without a C compiler ``stepper``
returns None and the caller keeps numpy.
"""

from __future__ import annotations

import hashlib
import weakref
from typing import Callable, Optional

import casadi as ca
import numpy as np

from knode_bench.codegen import BuildMemo, can_compile, external_library, native
from knode_bench.integrators import rk4_step
from knode_bench.models.base import DynamicsModel

_BUILT = BuildMemo(16)  # compiled batch steps of this process, by content
# ... and by model object (models are immutable; a process reuses loaded ones)
_BY_MODEL: "weakref.WeakKeyDictionary[DynamicsModel, dict]" = weakref.WeakKeyDictionary()
BatchStep = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (x (B, nx), u (B, nu)) -> x'


def _kernel_rate(model: DynamicsModel, kern, core) -> ca.Function:
    """(x, u, theta) -> xdot: the model's physics plus its residual through the C kernel."""
    nx, nu = model.layout.nx, model.layout.nu
    base, _ = model.casadi_split()
    k = len(kern.in_idx)
    x, u, th = ca.MX.sym("x", nx), ca.MX.sym("u", nu), ca.MX.sym("theta", kern.n_parameters)
    feats = ca.vertcat(x, u)
    z = (feats[list(kern.in_idx)] - th[:k]) / th[k:2 * k]
    y = core[0](z, th)
    rows = [ca.MX(1, 1)] * nx
    for j, i in enumerate(kern.out_idx):
        rows[i] = th[2 * k + j] * y[j]
    return ca.Function("rate", [x, u, th], [base(x, u) + ca.vertcat(*rows)])


def stepper(model: DynamicsModel, dt: float, batch: int) -> Optional[BatchStep]:
    """A compiled ``x_{k+1} = rk4_step(model.xdot, x_k, u_k, dt)`` for ``batch`` rows at once,
    or None without a C compiler."""
    if not can_compile():
        return None
    own = _BY_MODEL.setdefault(model, {})  # a reused model object: no rebuild, no hashing
    key = (float(dt).hex(), batch)
    if key not in own:
        own[key] = _compiled_step(model, dt, batch)
    fn, kern, par = own[key], model.residual_kernel(), model.parametric_residual()
    if fn is None:
        return None
    if kern is not None or par is not None:
        theta = kern.parameters() if kern is not None else par.theta
        return lambda xs, us: np.asarray(fn(xs.T, us.T, theta)[0]).T
    return lambda xs, us: np.asarray(fn(xs.T, us.T)[0]).T


def _compiled_step(model: DynamicsModel, dt: float, batch: int):
    """The native batch step of :func:`stepper` (with a C kernel: theta is its third
    input), from the process memo by content; None if the kernel does not compile."""
    nx, nu = model.layout.nx, model.layout.nu
    kern = model.residual_kernel()
    if kern is not None:
        def build_kernel_step():
            core = external_library(kern.name, kern.c_source(kern.name),
                                    (f"{kern.name}_val", f"{kern.name}_jac"))
            if core is None:  # no working compiler after all
                return None
            rate = _kernel_rate(model, kern, core)
            x, u = ca.MX.sym("x", nx), ca.MX.sym("u", nu)
            th = ca.MX.sym("theta", kern.n_parameters)
            f = lambda a, b: rate(a, b, th)  # noqa: E731
            one = ca.Function("ol_step", [x, u, th], [rk4_step(f, x, u, dt)])
            X, U = ca.MX.sym("X", nx, batch), ca.MX.sym("U", nu, batch)
            mapped = one.map(batch)(X, U, th)
            name = f"ol_rk4_{kern.name}_b{batch}_{_tag(dt)}"
            return native(ca.Function(name, [X, U, th], [mapped]), (kern.c_source(kern.name),))
        # the code depends on the structure (and the physics) only: any weights share it
        base_fn = model.casadi_split()[0]
        key = f"kernel|{kern.name}|{batch}|{float(dt).hex()}|{_tag(base_fn.serialize())}"
        return _BUILT.get(key, build_kernel_step)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
    par = model.parametric_residual()
    if par is not None:  # physics + residual of (x, u, theta): the code is the structure's
        th = ca.SX.sym("theta", par.theta.size)
        base_fn = model.casadi_split()[0]
        rate = ca.Function("rate", [x, u, th], [base_fn(x, u) + par.fn(x, u, th)])
        one = ca.Function("ol_step", [x, u, th],
                          [rk4_step(lambda a, b: rate(a, b, th), x, u, dt)])
        name = f"ol_rk4_{par.name}_b{batch}_{_tag(one.serialize())}"
    else:
        cont = model.casadi_function()
        one = ca.Function("ol_step", [x, u], [rk4_step(lambda a, b: cont(a, b), x, u, dt)])
        name = f"ol_rk4_{model.name}_b{batch}_{_tag(one.serialize())}"

    def build_step():
        X, U = ca.MX.sym("X", nx, batch), ca.MX.sym("U", nu, batch)  # a loop over the batch
        thm = [ca.MX.sym("theta", par.theta.size)] if par is not None else []
        return native(ca.Function(name, [X, U, *thm], [one.map(batch)(X, U, *thm)]))
    return _BUILT.get(name, build_step)  # the name holds the content hash


def _tag(content) -> str:
    return hashlib.sha256(repr(content).encode()).hexdigest()[:10]
