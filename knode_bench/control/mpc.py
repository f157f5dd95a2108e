"""Receding-horizon controller: warm start by shifting, failure fallback, per-step records."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Optional, Protocol

import numpy as np

from knode_bench.config.checks import declare, in_range, integer, optional, positive
from knode_bench.control.motor import (FirstOrderMotor, RotorEstimate, delayed_reference,
                                       lagged_step_function)
from knode_bench.control.ocp import OCP, Actuation, CostWeights, build_ocp
from knode_bench.control.solvers import SolveOutcome
from knode_bench.models.base import DynamicsModel
from knode_bench.physics.motors import rotor_wrench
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
        motor: the MPC's motor model (control.motor.FirstOrderMotor: rotor speeds as
            states, commanded speeds as inputs); None: the 12-state MPC, whose wrench is
            held over each step.
    """

    def __init__(self, model: DynamicsModel, vehicle: VehicleParams, solver: OCPSolver,
                 horizon: int = 20, dt: float = 0.05, weights=None,
                 tilt_max_deg: Optional[float] = None,
                 actuation: Optional[Actuation] = None,
                 motor: Optional[FirstOrderMotor] = None) -> None:
        self.model, self.vehicle, self.solver = model, vehicle, solver
        self.horizon, self.dt = int(horizon), float(dt)
        self.weights = weights if weights is not None else CostWeights()
        self.motor = motor
        self._rotors: Optional[RotorEstimate] = None
        tau = None
        if motor is not None:
            if actuation is not None or model.layout.nx != 12:
                raise ValueError(f"mpc.motor=first_order is invalid for model {model.name} "
                                 f"({model.layout.nx} states) with this actuation; allowed: "
                                 "mpc.motor=none")
            tau = motor.tau(vehicle)
            actuation = Actuation.rotor_speeds(vehicle)
            self._rotors = RotorEstimate(vehicle, tau, motor.delay_of(vehicle),
                                         lagged_step_function(model, vehicle, tau,
                                                              self.dt))
        self.actuation = actuation if actuation is not None else Actuation.motor_forces(vehicle)
        self.ocp = build_ocp(model, vehicle, self.horizon, self.dt, self.weights, tilt_max_deg,
                             self.actuation, motor_tau=tau)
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
        if self._rotors is not None:  # and the rotors at hover speed, commanded to stay
            self._rotors.reset()
            xs = self._with_rotors(xs)
        forces = np.repeat(self._hover_forces[None], self.horizon, axis=0)
        self._w, self._lam, self.failures = self.ocp.pack(xs, forces), None, 0

    def _with_rotors(self, xs: np.ndarray) -> np.ndarray:
        """States (K, 12) with the hover rotor speeds appended (K, 16): the motor-aware OCP's
        reference (the rotor speeds carry no weight) and initial guess."""
        return np.hstack([xs, np.repeat(self._hover_forces[None], len(xs), axis=0)])

    def set_residual_parameters(self, theta: np.ndarray) -> None:
        """Fly another set of the learned residual's numbers (online learning): swapped into
        the compiled step, no recompilation (solvers.RTISolver.set_parameters)."""
        setter = getattr(self.solver, "set_parameters", None)
        if setter is None:
            raise ValueError(f"mpc.solver={type(self.solver).__name__} is invalid for an online "
                             "model; allowed: RTISolver (mpc=rti)")
        setter(theta)

    def step(self, x: np.ndarray, xref: np.ndarray,
             uref: Optional[np.ndarray] = None, rotors: Optional[np.ndarray] = None) -> MPCStep:
        """Solve at state x (nx,) for the reference xref (N+1, nx) and return the input.

        ``uref`` (N, nu): the input each stage is regularised towards (default: the
        actuation's u_ref, e.g. hover, at every stage). ``rotors`` (4,) rad/s: the rotor
        speeds now, from a plant that reports them (a motor-aware MPC; else it uses its own
        estimate; the 12-state MPC ignores them). The returned u is the wrench the
        commanded speeds give when settled (what a sampled plant takes).
        """
        nx_model = self.model.layout.nx
        if xref.shape != (self.horizon + 1, nx_model):
            raise ValueError(f"xref must have shape {(self.horizon + 1, nx_model)}, got {xref.shape}")
        if self._w is None:
            self.reset(x, xref)
        if self._rotors is not None:  # [x, omega] at the delay's end, and the reference there
            x = self._rotors.initial_state(x, rotors)
            xref = self._with_rotors(delayed_reference(xref, self.dt, self._rotors.delay))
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
        if self._rotors is None:
            u = self.actuation.matrix @ w[nx: nx + nf]  # the first stage's input
        else:  # the commanded speeds, within their bounds even when a solve failed
            cmd = np.clip(w[nx: nx + nf], self.actuation.lower, self.actuation.upper)
            u = rotor_wrench(cmd, self.vehicle)
            self._rotors.commit(cmd, self.dt)
        self._w = self.ocp.shifted(w)  # the warm start of the next step
        xs_plan = self.ocp.states(w)[:, :nx_model]
        return MPCStep(u=u, plan=xs_plan, success=out.success, status=out.status,
                       iterations=out.iterations, solve_time=elapsed, fallback=fallback)
