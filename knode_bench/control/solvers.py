"""Solvers for the OCP: real-time iteration (fast default) and the exact NLP (reference).

Both take a warm start w (and multipliers) and the parameters p and return a SolveOutcome;
neither raises on a failed solve: the MPC decides what to apply.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Optional

import casadi as ca
import numpy as np

from knode_bench.config.checks import Rule, boolean, declare, enforce, integer, one_of
from knode_bench.codegen import (BuildMemo, compiled, external_library, native,
                                 subnormals_flushed)
from knode_bench.control.ocp import OCP
from knode_bench.control.riccati import riccati_key, riccati_step_function

# Riccati steps built in this process, by structure (riccati_key): ~0.3 s saved per job
_BUILT = BuildMemo(16)


def _takes_theta(fn) -> bool:
    """Whether a built Riccati step reads the kernel's theta (w, p, theta)."""
    return fn.n_in() == 3


@dataclass(frozen=True)
class SolveOutcome:
    """w: new primal guess; lam_g: constraint multipliers; success, status, iterations."""

    w: np.ndarray
    lam_g: Optional[np.ndarray]
    success: bool
    status: str
    iterations: int


def _maybe_compiled(fn: ca.Function, jit: bool) -> ca.Function:
    return compiled(fn) if jit else fn


KERNEL_WEIGHTS = ("runtime", "literal")  # the MLP kernel's weights: an input, or constants
QP_PLUGINS = ("qrqp", "osqp", "qpoases", "proxqp", "hpipm", "daqp")  # CasADi conic plugins
NLP_PLUGINS = ("ipopt", "sqpmethod", "fatrop")  # CasADi nlpsol plugins (never HSL in ipopt)


def _plugins(names, has) -> str:
    return ", ".join(n for n in names if has(n))


@declare(qp_solver=Rule(lambda v: isinstance(v, str) and ca.has_conic(v),
                        "a CasADi QP plugin available here: " + _plugins(QP_PLUGINS, ca.has_conic)),
         iterations=integer(1), jit=boolean(), riccati=boolean(),
         hold_residual_jacobian=boolean(), compiled_residual=boolean(),
         kernel_weights=one_of(*KERNEL_WEIGHTS))
class RTISolver:
    """Gauss-Newton real-time iteration (Diehl et al. 2005) on the multiple-shooting OCP.

    One QP per control step, linearised at the shifted previous solution. The cost is a
    linear least-squares cost, so its Hessian is exact and constant (Gauss-Newton = Newton
    on the cost); only the dynamics are linearised. The QP data (gaps, their Jacobians
    mapped over the horizon) is one code-generated, -O3 compiled CasADi function; the QP is
    solved by CasADi's sparse active-set solver ``qrqp`` (or any conic plugin named in
    ``qp_solver``). ``iterations`` > 1 turns it into a full Gauss-Newton SQP.

    With a learned MLP residual (``compiled_residual``), the network is the C kernel of
    :mod:`knode_bench.models.mlp_kernel` inside the compiled Riccati step, and its weights
    are a runtime input (``kernel_weights="runtime"``): one library per architecture, and
    :meth:`set_parameters` swaps a model's weights without recompiling.
    ``kernel_weights="literal"`` compiles them into the code (one library per model; the
    benchmark's reference).
    """

    def __init__(self, qp_solver: str = "qrqp", iterations: int = 1, jit: bool = True,
                 riccati: bool = True, hold_residual_jacobian: bool = True,
                 compiled_residual: bool = True, kernel_weights: str = "runtime",
                 qp_options: Optional[dict] = None) -> None:
        self.qp_solver, self.iterations, self.jit = qp_solver, iterations, jit
        self.riccati = riccati
        self.hold_residual_jacobian = hold_residual_jacobian
        self.compiled_residual = compiled_residual
        self.kernel_weights = kernel_weights
        self.qp_fallbacks = 0  # steps where an active inequality needed the general QP
        self.qp_options = dict(qp_options or {})
        self.name = "rti" if iterations == 1 else f"gn-sqp{iterations}"
        enforce(self, "mpc.solver")

    def prepare(self, ocp: OCP) -> None:
        self._ocp = ocp
        self._data = self._qp = None  # the general QP: built on first need (below)
        self.build_seconds = 0.0  # s spent building it inside solve (not solve time)
        self._theta: tuple = ()
        self._riccati = self._riccati_function(ocp) if self.riccati else None
        if not self.riccati:
            self._general_qp()

    def _general_qp(self) -> None:
        """The general QP's data function and solver. With the Riccati step it is only
        needed when an inequality is active, so it is built (not compiled) the first time
        that happens: most flights never pay for its symbolic Jacobians."""
        ocp = self._ocp
        w, p = ocp.w, ocp.p
        hess = ca.hessian(ocp.cost, w)[0]
        grad = ca.gradient(ocp.cost, w)
        jac = ca.jacobian(ocp.g, w)
        self._data = _maybe_compiled(
            ca.Function("qp_data", [w, p], [grad, ocp.g, jac, hess]), self.jit and not self.riccati)
        opts = {"error_on_fail": False}
        if self.qp_solver == "qrqp":
            opts.update(print_iter=False, print_header=False, print_info=False)
        elif self.qp_solver == "osqp":
            opts.update(osqp={"verbose": False, "eps_abs": 1e-8, "eps_rel": 1e-8})
        elif self.qp_solver == "qpoases":
            opts.update(printLevel="none")
        opts.update(self.qp_options)
        self._qp = ca.conic("qp", self.qp_solver, {"h": hess.sparsity(), "a": jac.sparsity()},
                            opts)

    def _riccati_function(self, ocp: OCP) -> ca.Function:
        """The Riccati step; with a learned MLP (and jit), its network is the C kernel of
        :mod:`knode_bench.models.mlp_kernel` compiled into the same library. Built once per
        process and structure (:func:`riccati_key`): a sweep worker's next job of the same
        structure (any weights, with the kernel) reuses it."""
        kern = ocp.residual_kernel if (self.compiled_residual and self.jit) else None
        key = riccati_key(ocp, self.hold_residual_jacobian, kern is not None,
                          self.kernel_weights == "literal") + f"/jit={self.jit}"
        fn = _BUILT.get(key, lambda: self._build_riccati(ocp, kern))
        self._theta = (kern.parameters(),) if kern is not None and _takes_theta(fn) else ()
        return fn

    def _build_riccati(self, ocp: OCP, kern) -> ca.Function:
        if kern is None:  # compiled: called natively (no CasADi Python layer per step)
            fn = riccati_step_function(ocp, self.hold_residual_jacobian)
            return native(fn) if self.jit else fn
        literal = self.kernel_weights == "literal"
        lib = f"{kern.name}_{kern.core.parameters_digest()}" if literal else kern.name
        source = kern.c_source(lib, literal=literal)
        core = external_library(lib, source, (f"{lib}_val", f"{lib}_jac"))
        if core is None:
            return _maybe_compiled(riccati_step_function(ocp, self.hold_residual_jacobian),
                                   self.jit)
        fn = riccati_step_function(ocp, self.hold_residual_jacobian, core)
        return native(fn, (source,))

    def set_parameters(self, theta: np.ndarray) -> None:
        """Swap the learned residual's numbers (``OCP.residual_kernel.parameters()`` layout)
        into the compiled step: no recompilation (online learning)."""
        if not self._theta:
            raise ValueError("this solver has no runtime residual parameters "
                             "(no compiled MLP kernel)")
        theta = np.asarray(theta, dtype=float).ravel()
        if theta.shape != self._theta[0].shape or not np.all(np.isfinite(theta)):
            raise ValueError(f"theta must be {self._theta[0].shape[0]} finite numbers, got "
                             f"shape {theta.shape}")
        self._theta = (theta,)

    def solve(self, w0: np.ndarray, p: np.ndarray, lam_g0: Optional[np.ndarray]) -> SolveOutcome:
        ocp = self._ocp
        w = np.asarray(w0, dtype=float).copy()
        lam = lam_g0
        success, status, iters = True, "ok", 0
        for _ in range(self.iterations):
            if self._riccati is not None:
                with subnormals_flushed():  # a GP far from its data underflows (codegen)
                    dw, viol = self._riccati(w, p, *self._theta)
                dw = np.asarray(dw).ravel()
                if float(np.asarray(viol).ravel()[0]) <= 1e-9 and np.all(np.isfinite(dw)):
                    w, iters, lam = w + dw, iters + 1, None
                    continue
                self.qp_fallbacks += 1
                if self._qp is None:
                    t0 = time.perf_counter()
                    self._general_qp()
                    self.build_seconds += time.perf_counter() - t0
            with subnormals_flushed():
                grad, g, jac, hess = self._data(w, p)
            g = np.asarray(g).ravel()
            args = dict(h=hess, g=grad, a=jac, lba=ocp.lbg - g, uba=ocp.ubg - g,
                        lbx=ocp.lbw - w, ubx=ocp.ubw - w)
            if lam is not None:
                args["lam_a0"] = lam
            with subnormals_flushed():
                sol = self._qp(**args)
            stats = self._qp.stats()
            iters += int(stats.get("iter_count", 1))
            dw = np.asarray(sol["x"]).ravel()
            if not stats.get("success", True) or not np.all(np.isfinite(dw)):
                success, status = False, str(stats.get("return_status", "qp_failed"))
                break
            w = w + dw
            lam = np.asarray(sol["lam_a"]).ravel()
        return SolveOutcome(w=w, lam_g=lam, success=success, status=status, iterations=iters)


@declare(plugin=Rule(lambda v: isinstance(v, str) and ca.has_nlpsol(v),
                     "a CasADi NLP plugin available here: " + _plugins(NLP_PLUGINS, ca.has_nlpsol)))
class NLPSolver:
    """The exact NLP solved to convergence by a CasADi nlpsol plugin (default ipopt + MUMPS).

    This is the accuracy reference for the real-time scheme. HSL linear solvers are never
    requested (a later solver in the same process segfaults after ma27/ma97 here).
    """

    def __init__(self, plugin: str = "ipopt", options: Optional[dict] = None) -> None:
        self.plugin = plugin
        enforce(self, "mpc.solver")
        self.options = dict(options or {})
        self.name = f"exact-{plugin}"

    def prepare(self, ocp: OCP) -> None:
        opts: dict = {"print_time": False, "error_on_fail": False}
        if self.plugin == "ipopt":
            opts["ipopt"] = {"print_level": 0, "sb": "yes", "tol": 1e-8,
                             "linear_solver": "mumps", "max_iter": 200,
                             "warm_start_init_point": "yes"}
        for key, val in self.options.items():
            if isinstance(val, dict) and isinstance(opts.get(key), dict):
                opts[key].update(val)
            else:
                opts[key] = val
        nlp = {"x": ocp.w, "p": ocp.p, "f": ocp.cost, "g": ocp.g}
        self._solver = ca.nlpsol("mpc", self.plugin, nlp, opts)
        self._ocp = ocp

    def solve(self, w0: np.ndarray, p: np.ndarray, lam_g0: Optional[np.ndarray]) -> SolveOutcome:
        ocp = self._ocp
        args = dict(x0=w0, p=p, lbx=ocp.lbw, ubx=ocp.ubw, lbg=ocp.lbg, ubg=ocp.ubg)
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        sol = self._solver(**args)
        stats = self._solver.stats()
        w = np.asarray(sol["x"]).ravel()
        ok = bool(stats.get("success", False)) and bool(np.all(np.isfinite(w)))
        return SolveOutcome(w=w, lam_g=np.asarray(sol["lam_g"]).ravel(), success=ok,
                            status=str(stats.get("return_status", "unknown")),
                            iterations=int(stats.get("iter_count", -1)))
