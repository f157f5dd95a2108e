"""The MPC problem of Eq. 6 as a multiple-shooting NLP, for any DynamicsModel.

Decision variables, interleaved per stage:  w = [x_0, F_0, x_1, F_1, ..., F_{N-1}, x_N],
with F_k the actuation variables: by default the four motor forces (N), so the rotor limits
are simple bounds, and the model input u_k = A F_k (A the mixing matrix of Eq. 3); for the
cascade's translational model, the acceleration command itself (A = I) with its limits.
Parameters p = [x(k), Xref (N+1 x nx), Uref (N x nu)] (Uref: hover input, or the
reference's feed-forward acceleration in the cascade), and in the motor-aware OCP its tau.
Cost: sum_k |x_k - xref_k|_Q^2 + |u_k - uref_k|_R^2 + |x_N - xref_N|_P^2.
Constraints: x_0 = x(k); x_{k+1} = RK4(model, x_k, u_k, dt) (gaps); optionally the tilt
bound |phi|, |theta| <= tilt_max on every predicted state x_1..x_N: simple bounds, linear
in the decision variables, so every real-time-iteration QP honours them exactly.
"""

from __future__ import annotations

import functools
import weakref
from dataclasses import dataclass, field
from typing import Optional, Sequence

import casadi as ca
import numpy as np

from knode_bench.config.checks import declare, enforce, list_of, non_negative, positive
from knode_bench.control.motor import motor_stage
from knode_bench.integrators import rk4_step
from knode_bench.models.base import DynamicsModel
from knode_bench.models.residual import ResidualKernel
from knode_bench.physics import layout
from knode_bench.physics.motors import hover_speed, wrench_jacobian
from knode_bench.physics.params import VehicleParams


@dataclass(frozen=True)
class Actuation:
    """Decision inputs F (nf,) -> model input u = matrix @ F (nu,), with bounds on F.

    matrix (nu, nf); lower, upper (nf,) in F's units; u_ref (nu,) the input the cost
    regularises towards (hover thrust, or zero acceleration).
    """

    matrix: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    u_ref: np.ndarray

    @property
    def f_ref(self) -> np.ndarray:
        """F giving u_ref (exact for a square matrix, else least squares): the initial guess."""
        if self.matrix.shape[0] == self.matrix.shape[1]:
            return np.linalg.solve(self.matrix, self.u_ref)
        return np.linalg.lstsq(self.matrix, self.u_ref, rcond=None)[0]

    @classmethod
    def motor_forces(cls, vehicle: VehicleParams) -> "Actuation":
        """The four motor forces (N) within the rotor limits; u = [thrust, moments]."""
        return cls(vehicle.mixing, np.full(4, vehicle.motor_force_min),
                   np.full(4, vehicle.motor_force_max), vehicle.hover_input)

    @classmethod
    def rotor_speeds(cls, vehicle: VehicleParams) -> "Actuation":
        """Commanded rotor speeds (rad/s) within the rotor limits (the motor-aware MPC,
        control.motor): ``matrix`` is the wrench linearised at hover, J = d u / d omega, so
        the cost's input term is |J (omega_cmd - omega_hover)|_R^2 (u_ref = J omega_hover)."""
        w_h = np.full(4, hover_speed(vehicle))
        jac = wrench_jacobian(w_h, vehicle)
        return cls(jac, np.full(4, vehicle.rotor_speed_min), np.full(4, vehicle.rotor_speed_max),
                   jac @ w_h)


@declare(max_acc=positive("m/s^2"))
def acceleration_command(max_acc: float = 5.0) -> Actuation:
    """World-frame acceleration command (m/s^2) bounded per axis by max_acc (the cascade)."""
    return Actuation(np.eye(3), np.full(3, -max_acc), np.full(3, max_acc), np.zeros(3))


def _three(unit: str):
    return list_of(non_negative(unit), length=3)


@declare(pos=_three("1/m^2"), vel=_three("1/(m/s)^2"), acc=_three("1/(m/s^2)^2"),
         terminal_scale=non_negative("1"))
@dataclass(frozen=True)
class TranslationalWeights:
    """Diagonal weights of the cascade's MPC, 1/(unit)^2: position, velocity, acceleration."""

    pos: Sequence[float] = (20.0, 20.0, 20.0)  # 1/m^2
    vel: Sequence[float] = (2.0, 2.0, 2.0)  # 1/(m/s)^2
    acc: Sequence[float] = (0.1, 0.1, 0.1)  # 1/(m/s^2)^2
    terminal_scale: float = 5.0  # P = terminal_scale * Q

    def __post_init__(self) -> None:
        enforce(self, "mpc.weights")

    def q(self) -> np.ndarray:
        return np.diag(np.concatenate([self.pos, self.vel]).astype(float))

    def r(self) -> np.ndarray:
        return np.diag(np.asarray(self.acc, dtype=float))


@declare(pos=_three("1/m^2"), vel=_three("1/(m/s)^2"), euler=_three("1/rad^2"),
         rates=_three("1/(rad/s)^2"), thrust=non_negative("1/N^2"),
         moments=_three("1/(N*m)^2"), terminal_scale=non_negative("1"))
@dataclass(frozen=True)
class CostWeights:
    """Diagonal weights; units are 1/(unit of the component)^2 so the cost is dimensionless."""

    pos: Sequence[float] = (20.0, 20.0, 20.0)  # 1/m^2
    vel: Sequence[float] = (2.0, 2.0, 2.0)  # 1/(m/s)^2
    euler: Sequence[float] = (1.0, 1.0, 1.0)  # 1/rad^2
    rates: Sequence[float] = (0.1, 0.1, 0.1)  # 1/(rad/s)^2
    thrust: float = 10.0  # 1/N^2
    moments: Sequence[float] = (1e4, 1e4, 1e4)  # 1/(N*m)^2
    terminal_scale: float = 5.0  # P = terminal_scale * Q

    def __post_init__(self) -> None:
        enforce(self, "mpc.weights")

    def q(self) -> np.ndarray:
        return np.diag(np.concatenate([self.pos, self.vel, self.euler, self.rates]).astype(float))

    def r(self) -> np.ndarray:
        return np.diag(np.concatenate([[self.thrust], self.moments]).astype(float))


@dataclass
class OCP:
    """Symbolic multiple-shooting problem; solvers read its pieces."""

    horizon: int
    dt: float
    w: ca.MX
    p: ca.MX
    cost: ca.MX
    g: ca.MX
    lbg: np.ndarray
    ubg: np.ndarray
    lbw: np.ndarray
    ubw: np.ndarray
    mixing: np.ndarray  # (nu, nf): u = mixing @ F
    n_eq: int
    # x_{k+1} = stage_step(x_k, F_k), xdot = continuous(x, F);
    # hessians = (d2J/dx_k^2, d2J/dF_k^2, d2J/dx_N^2)
    stage_step: ca.Function
    continuous: ca.Function
    split: tuple  # (physics part, learned residual or None) of `continuous`
    hessians: tuple
    nx: int = layout.NX
    nf: int = layout.NU
    residual_kernel: Optional[ResidualKernel] = None  # the residual with a C core, if any
    meta: dict = field(default_factory=dict)
    # s, the motor-aware OCP's rotor time constant (control.motor): x = [x, omega], F =
    # omega_cmd, one stage = the lagged RK4 step; None: the 12-state OCP (F = motor forces)
    motor_tau: Optional[float] = None

    @property
    def n_stage(self) -> int:
        return self.nx + self.nf

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """States (N+1, nx) and actuation variables (N, nf) from a flat w."""
        w = np.asarray(w, dtype=float).ravel()
        body = w[: self.horizon * self.n_stage].reshape(self.horizon, self.n_stage)
        xs = np.vstack([body[:, : self.nx], w[-self.nx:]])
        return xs, body[:, self.nx:]

    @functools.cached_property
    def _state_index(self) -> np.ndarray:
        """(N+1, nx) positions of the states x_0..x_N in w."""
        starts = np.arange(self.horizon + 1) * self.n_stage
        return starts[:, None] + np.arange(self.nx)[None, :]

    def states(self, w: np.ndarray) -> np.ndarray:
        """The states (N+1, nx) of w: ``unpack(w)[0]`` in one indexing operation."""
        return np.asarray(w, dtype=float)[self._state_index]

    def shifted(self, w: np.ndarray) -> np.ndarray:
        """w advanced by one stage (the warm start of the next step): states x_1..x_N, x_N
        and inputs F_1..F_{N-1}, F_{N-1}; equals ``pack`` of the shifted ``unpack(w)``."""
        w = np.asarray(w, dtype=float)
        n, s, nx = self.horizon, self.n_stage, self.nx
        out = np.empty_like(w)
        out[: (n - 1) * s] = w[s: n * s]
        out[(n - 1) * s: (n - 1) * s + nx] = w[n * s:]
        out[(n - 1) * s + nx: n * s] = w[(n - 1) * s + nx: n * s]
        out[n * s:] = w[n * s:]
        return out

    def pack(self, xs: np.ndarray, forces: np.ndarray) -> np.ndarray:
        body = np.hstack([xs[:-1], forces]).ravel()
        return np.concatenate([body, xs[-1]])

    def params(self, x0: np.ndarray, xref: np.ndarray, u_ref: np.ndarray) -> np.ndarray:
        """p from x0 (nx,), xref (N+1, nx) and u_ref (nu,) for every stage or (N, nu)."""
        u_ref = np.asarray(u_ref, dtype=float)
        if u_ref.shape != (self.horizon, self.mixing.shape[0]):
            u_ref = np.broadcast_to(u_ref, (self.horizon, self.mixing.shape[0]))
        tau = [] if self.motor_tau is None else [self.motor_tau]  # s
        return np.concatenate([np.ravel(x0), np.ravel(xref), np.ravel(u_ref), tau])


# OCPs built per model object (a process reuses a loaded model job after job, see
# experiments.common.build_node): an OCP is never changed after it is built
_BUILT: "weakref.WeakKeyDictionary[DynamicsModel, dict]" = weakref.WeakKeyDictionary()


def build_ocp(model: DynamicsModel, vehicle: VehicleParams, horizon: int, dt: float,
              weights, tilt_max_deg: Optional[float] = None,
              actuation: Optional[Actuation] = None, motor_tau: Optional[float] = None) -> OCP:
    """Build the NLP of Eq. 6 for ``model`` with an explicit-RK4 discretisation.

    ``weights`` has q() (nx, nx) and r() (nu, nu); ``actuation`` defaults to the motor forces.
    ``motor_tau`` (s): the motor-aware OCP (control.motor): rotor speeds as states (not
    weighted), commanded speeds as inputs (``actuation``: control.motor.rotor_speed_actuation).
    Built once per model object and settings; the same arguments return the same OCP.
    """
    act = actuation if actuation is not None else Actuation.motor_forces(vehicle)
    key = (repr(vehicle), int(horizon), float(dt).hex(), repr(weights), repr(tilt_max_deg),
           repr(motor_tau),
           *(np.asarray(a, dtype=float).tobytes() + repr(np.shape(a)).encode()
             for a in (act.matrix, act.lower, act.upper, act.u_ref)))
    built = _BUILT.setdefault(model, {})
    if key not in built:
        built[key] = _build_ocp(model, vehicle, horizon, dt, weights, tilt_max_deg, act,
                                motor_tau)
    return built[key]


def _build_ocp(model: DynamicsModel, vehicle: VehicleParams, horizon: int, dt: float,
               weights, tilt_max_deg: Optional[float], act: Actuation,
               motor_tau: Optional[float] = None) -> OCP:
    if horizon < 1:
        raise ValueError(f"mpc.horizon must be an integer >= 1, got {horizon}")
    if not dt > 0:
        raise ValueError(f"mpc.dt must be > 0 s, got {dt}")
    n_rotors = 0 if motor_tau is None else 4  # rotor-speed states of the motor-aware OCP
    nx, n = model.layout.nx + n_rotors, horizon
    nu = act.matrix.shape[1]  # decision inputs per stage
    mixing = act.matrix
    if mixing.shape[0] != model.layout.nu:
        raise ValueError(f"the actuation gives {mixing.shape[0]} model inputs, the model "
                         f"{model.name} takes {model.layout.nu} ({', '.join(model.layout.inputs)})")
    Q, R = weights.q(), weights.r()
    Q = np.pad(Q, (0, n_rotors)) if Q.shape == (model.layout.nx,) * 2 else Q  # omega: weight 0
    if Q.shape != (nx, nx) or R.shape != (model.layout.nu,) * 2:
        raise ValueError(f"mpc.weights ({type(weights).__name__}) are for another layout: "
                         f"Q {Q.shape}, R {R.shape}; model {model.name} has nx={nx}, "
                         f"nu={model.layout.nu}")
    if motor_tau is None:
        f = model.casadi_function()
        xs, fs = ca.SX.sym("x", nx), ca.SX.sym("F", nu)
        us = ca.mtimes(ca.DM(mixing), fs)
        cont = ca.Function("xdot_F", [xs, fs], [f(xs, us)])
        step = ca.Function("rk4_step", [xs, fs], [rk4_step(cont, xs, fs, dt)])
        base, residual = model.casadi_split()
        split = (ca.Function("base_F", [xs, fs], [base(xs, us)]),
                 None if residual is None else ca.Function("res_F", [xs, fs], [residual(xs, us)]))
    else:  # split: the rigid body's (x, u) parts, for the lagged step's chain rule
        step, cont = motor_stage(model, vehicle, dt, motor_tau)
        split = model.casadi_split()
    stages = step.map(n)

    w = ca.MX.sym("w", n * (nx + nu) + nx)
    # the motor-aware OCP's last parameter: its tau (s), an input of the compiled Riccati step
    p = ca.MX.sym("p", nx + nx * (n + 1) + model.layout.nu * n + (n_rotors > 0))
    body = ca.reshape(w[: n * (nx + nu)], nx + nu, n)
    X = ca.horzcat(body[:nx, :], w[n * (nx + nu):])
    Fm = body[nx:, :]
    x0 = p[:nx]
    Xref = ca.reshape(p[nx: nx + nx * (n + 1)], nx, n + 1)
    u_ref = ca.reshape(p[nx + nx * (n + 1): nx + nx * (n + 1) + model.layout.nu * n],
                       model.layout.nu, n)

    P = weights.terminal_scale * Q
    U = ca.mtimes(ca.DM(mixing), Fm)
    E = X - Xref
    cost = (ca.sum2(ca.sum1(E[:, :n] * ca.mtimes(ca.DM(Q), E[:, :n])))
            + ca.sum2(ca.sum1((U - u_ref) * ca.mtimes(ca.DM(R), U - u_ref)))
            + ca.dot(E[:, n], ca.mtimes(ca.DM(P), E[:, n])))

    gaps = stages(X[:, :n], Fm) - X[:, 1:]
    g_parts = [X[:, 0] - x0, ca.vec(gaps)]
    lbg, ubg = [np.zeros(nx * (n + 1))], [np.zeros(nx * (n + 1))]
    lbw = np.full(w.shape[0], -np.inf)
    ubw = np.full(w.shape[0], np.inf)
    for k in range(n):
        sl = slice(k * (nx + nu) + nx, (k + 1) * (nx + nu))
        lbw[sl], ubw[sl] = act.lower, act.upper
    if tilt_max_deg is not None:  # roll/pitch bounds on the predicted states x_1..x_N
        if not 0 < tilt_max_deg < 90:
            raise ValueError(f"mpc.tilt_max_deg must be in (0, 90) deg, got {tilt_max_deg}")
        if model.layout.nx != layout.NX:
            raise ValueError("mpc.tilt_max_deg needs a model with attitude states; "
                             f"{model.name} has {', '.join(model.layout.state)}")
        tilt = np.deg2rad(tilt_max_deg)
        for k in range(1, n + 1):
            start = k * (nx + nu) + layout.EULER.start
            lbw[start:start + 2], ubw[start:start + 2] = -tilt, tilt
    return OCP(horizon=n, dt=dt, w=w, p=p, cost=cost, g=ca.vertcat(*g_parts),
               lbg=np.concatenate(lbg), ubg=np.concatenate(ubg), lbw=lbw, ubw=ubw,
               mixing=mixing, n_eq=nx * (n + 1), stage_step=step, continuous=cont, split=split,
               hessians=(2 * Q, 2 * mixing.T @ R @ mixing, 2 * P), nx=nx, nf=nu,
               residual_kernel=model.residual_kernel(),
               meta={"model": model.name, "tilt_max_deg": tilt_max_deg, "vehicle": vehicle},
               motor_tau=motor_tau)
