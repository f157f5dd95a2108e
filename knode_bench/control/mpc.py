"""Receding-horizon controller: warm start by shifting, failure fallback, per-step records."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Optional, Protocol

import numpy as np

from knode_bench.config.checks import declare, in_range, integer, optional, positive
from knode_bench.control.ocp import OCP, Actuation, CostWeights, build_ocp
from knode_bench.control.solvers import SolveOutcome
from knode_bench.models.base import DynamicsModel
from knode_bench.physics.params import VehicleParams


class OCPSolver(Protocol):
    name: str

    def prepare(self, ocp: OCP) -> None: ...

    def solve(self, w0: np.ndarray, p: np.ndarray,
              lam_g0: Optional[np.ndarray]) -> SolveOutcome: ...


@dataclass(frozen=True)
class MPCStep:
    """What one control step applied and how the solve went (solve_time in s)."""

    u: np.ndarray
    plan: np.ndarray
    success: bool
    status: str
    iterations: int
    solve_time: float
    fallback: bool


@declare(horizon=integer(1), dt=positive("s"),
         tilt_max_deg=optional(in_range(0, 90, "deg", lo_open=True, hi_open=True)))
class MPC:
    """Nonlinear MPC of Eq. 6 around any DynamicsModel.

    Args:
        model: the prediction model (nominal, oracle, GP, KNODE ...).
        vehicle: rotor limits and the hover input.
        solver: an OCPSolver (RTISolver or NLPSolver), chosen by config.
        horizon: N, number of shooting intervals.
        dt: MPC sampling interval, s (also the control update period).
        weights: stage/terminal/input weights.
        tilt_max_deg: optional bound on |roll| and |pitch| of the predicted states, deg.
        actuation: what the MPC decides (default: the four motor forces of ``vehicle``).
    """

    def __init__(self, model: DynamicsModel, vehicle: VehicleParams, solver: OCPSolver,
                 horizon: int = 20, dt: float = 0.05, weights=None,
                 tilt_max_deg: Optional[float] = None,
                 actuation: Optional[Actuation] = None) -> None:
        self.model, self.vehicle, self.solver = model, vehicle, solver
        self.horizon, self.dt = int(horizon), float(dt)
        self.weights = weights if weights is not None else CostWeights()
        self.actuation = actuation if actuation is not None else Actuation.motor_forces(vehicle)
        self.ocp = build_ocp(model, vehicle, self.horizon, self.dt, self.weights, tilt_max_deg,
                             self.actuation)
        self.solver.prepare(self.ocp)
        self._hover_forces = self.actuation.f_ref
        self._w: Optional[np.ndarray] = None
        self._lam: Optional[np.ndarray] = None
        self.failures = 0

    def reset(self, x0: np.ndarray, xref: Optional[np.ndarray] = None) -> None:
        """Initial guess: states along the reference (or held at x0), motors at hover."""
        xs = np.repeat(np.asarray(x0, dtype=float)[None], self.horizon + 1, axis=0)
        if xref is not None:
            xs = np.array(xref, dtype=float)
            xs[0] = x0
        forces = np.repeat(self._hover_forces[None], self.horizon, axis=0)
        self._w, self._lam, self.failures = self.ocp.pack(xs, forces), None, 0

    def set_residual_parameters(self, theta: np.ndarray) -> None:
        """Fly another set of the learned residual's numbers (online learning): swapped into
        the compiled step, no recompilation (solvers.RTISolver.set_parameters)."""
        setter = getattr(self.solver, "set_parameters", None)
        if setter is None:
            raise ValueError(f"mpc.solver={type(self.solver).__name__} is invalid for an online "
                             "model; allowed: RTISolver (mpc=rti)")
        setter(theta)

    def step(self, x: np.ndarray, xref: np.ndarray,
             uref: Optional[np.ndarray] = None) -> MPCStep:
        """Solve at state x (nx,) for the reference xref (N+1, nx) and return the input.

        ``uref`` (N, nu): the input each stage is regularised towards (default: the
        actuation's u_ref, e.g. hover, at every stage).
        """
        if xref.shape != (self.horizon + 1, self.ocp.nx):
            raise ValueError(f"xref must have shape {(self.horizon + 1, self.ocp.nx)}, got {xref.shape}")
        if self._w is None:
            self.reset(x, xref)
        w0 = self._w.copy()  # the shifted plan, from the measured state
        w0[: self.ocp.nx] = x
        p = self.ocp.params(x, xref, self.actuation.u_ref if uref is None else uref)
        built = getattr(self.solver, "build_seconds", 0.0)
        t0 = time.perf_counter()
        out = self.solver.solve(w0, p, self._lam)
        # a one-off build of solver code on first need is setup, not solve time
        elapsed = time.perf_counter() - t0 - (getattr(self.solver, "build_seconds", 0.0) - built)
        if out.success:
            w, fallback = out.w, False
            self._lam = out.lam_g
        else:  # apply the shifted previous plan; never crash the run
            self.failures += 1
            w, fallback = w0, True
            self._lam = None
        nx, nf = self.ocp.nx, self.ocp.nf
        u = self.actuation.matrix @ w[nx: nx + nf]  # the first stage's input
        self._w = self.ocp.shifted(w)  # the warm start of the next step
        xs_plan = self.ocp.states(w)
        return MPCStep(u=u, plan=xs_plan, success=out.success, status=out.status,
                       iterations=out.iterations, solve_time=elapsed, fallback=fallback)
