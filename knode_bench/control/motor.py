"""Motor-aware MPC (mpc/motor=first_order): rotor speeds as states, commanded speeds as inputs.

The MPC's state becomes [x (12), omega (4) rad/s] and its decision inputs the commanded
rotor speeds omega_cmd (4) rad/s, bounded by the vehicle's rotor limits. One stage is
:func:`knode_bench.integrators.rk4_lagged_step`: the lag solved exactly (exp(-dt/tau)), the
rigid body RK4 with the wrench of the exact speeds at its stage times; the model (nominal,
KNODE, GP: its residual stays on the rigid body's derivatives and reads [x, u] with u the
wrench of the actual rotor speeds) is unchanged. tau = vehicle.motor_tau * tau_scale.

The cost keeps the 12-state MPC's input weight, on the wrench linearised at hover:
|J (omega_cmd - omega_ref)|_R^2, J = d u / d omega at the hover speed (physics.motors), so
near hover both MPCs weigh their inputs alike; the rotor speeds themselves are not penalised.

Where the rotor speeds come from: a plant that has them (RotorPy) reports them with every
segment (PlantSegment.rotors); otherwise :class:`RotorEstimate` propagates the motor model
from the commands it sent.

A pure command delay (``delay`` s; a multiple of the plant's sample time, checked before a
run) is handled by prediction: the commands still in flight live in the controller's buffer,
the MPC's initial state is the measured state propagated over the delay with them, and its
reference is the reference at t + delay (interpolated along the horizon), so its first input
is the one the motors will see when it arrives. A delay shorter than one MPC step is one
partial prediction step with the previous command.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import casadi as ca
import numpy as np

from knode_bench.config.checks import declare, enforce, non_negative, optional, positive
from knode_bench.integrators import lag_substeps, rk4_lagged_step
from knode_bench.physics import layout
from knode_bench.physics.motors import (decay, hover_speed, lagged_speeds, motor_xdot,
                                        rotor_wrench)
from knode_bench.physics.ops import CASADI
from knode_bench.physics.params import VehicleParams

NR = 4  # rotors
ROTOR_STATES = slice(layout.NX, layout.NX + NR)  # rad/s, in the motor-aware MPC's state


@declare(tau_scale=positive("1"), delay=optional(non_negative("s")))
@dataclass(frozen=True)
class FirstOrderMotor:
    """The MPC's motor model: first-order rotors of time constant
    ``vehicle.motor_tau * tau_scale`` (s), commands arriving ``delay`` s after they are sent
    (None: the vehicle's ``motor_delay``). ``tau_scale`` != 1: a mismatched motor model."""

    reusable = True
    is_motor_model = True  # read by config.validation (which models can take one)
    tau_scale: float = 1.0  # 1
    delay: Optional[float] = None  # s; None: vehicle.motor_delay

    def __post_init__(self) -> None:
        enforce(self, "mpc.motor")

    def tau(self, vehicle: VehicleParams) -> float:
        """The MPC's motor time constant, s."""
        return float(vehicle.motor_tau) * float(self.tau_scale)

    def delay_of(self, vehicle: VehicleParams) -> float:
        """The MPC's command delay, s."""
        return float(vehicle.motor_delay if self.delay is None else self.delay)


def no_motor() -> None:
    """mpc/motor=none: the 12-state MPC (its input the wrench, held over each step)."""
    return None


def lagged_step_function(model, vehicle: VehicleParams, tau: float, dt: float,
                         name: str = "lagged_step") -> ca.Function:
    """(xa (16,), omega_cmd (4,), h) -> xa after h s (h <= dt, symbolic): one
    :func:`rk4_lagged_step` of ``model`` through first-order rotors of time constant tau (s),
    with the sub-steps of a dt step (the delay's prediction)."""
    xa, cmd, h = ca.SX.sym("xa", layout.NX + NR), ca.SX.sym("cmd", NR), ca.SX.sym("h")
    f = model.casadi_function()
    x_next, w_next = _step(f, xa, cmd, h, tau, vehicle, lag_substeps(dt, tau))
    return ca.Function(name, [xa, cmd, h], [ca.vertcat(x_next, w_next)])


def _step(f, xa, cmd, h, tau: float, vehicle: VehicleParams, substeps: int):
    """(x_next, omega_next) of one lagged RK4 step of f from xa = [x, omega] (CasADi)."""
    wrench = lambda w: rotor_wrench(w, vehicle, CASADI)  # noqa: E731
    return rk4_lagged_step(f, xa[:layout.NX], xa[ROTOR_STATES], cmd, h, tau, wrench, substeps)


def motor_stage(model, vehicle: VehicleParams, dt: float, tau: float):
    """The motor-aware OCP's stage functions of (xa (16,), omega_cmd (4,)): (step -> xa_next
    over dt, continuous -> xa_dot). The step takes
    :func:`~knode_bench.integrators.lag_substeps` RK4 sub-steps (one at tau >= dt; five at
    tau = 10 ms, dt = 50 ms), so that RK4 samples the rotors' exp(-t / tau) finely enough."""
    xa, cmd = ca.SX.sym("xa", layout.NX + NR), ca.SX.sym("cmd", NR)
    x, w = xa[:layout.NX], xa[ROTOR_STATES]
    f = model.casadi_function()
    x_next, w_next = _step(f, xa, cmd, dt, tau, vehicle, lag_substeps(dt, tau))
    step = ca.Function("lagged_rk4_step", [xa, cmd], [ca.vertcat(x_next, w_next)])
    cont = ca.Function("xdot_motor", [xa, cmd], [ca.vertcat(
        f(x, rotor_wrench(w, vehicle, CASADI)), motor_xdot(w, cmd, tau))])
    return step, cont


class RotorEstimate:
    """The controller's side of the motors: the commands in flight (the delay buffer) and,
    for a plant that does not report them, the rotor speeds propagated from the commands.

    Times are the controller's clock (s, 0 at reset); a command sent at t acts from
    t + delay until the next one acts.
    """

    def __init__(self, vehicle: VehicleParams, tau: float, delay: float,
                 predict: ca.Function) -> None:
        self.vehicle, self.tau, self.delay, self._predict = vehicle, float(tau), float(delay), predict
        self.reset()

    def reset(self, omega: Optional[np.ndarray] = None) -> None:
        """At t = 0 the rotors turn at omega (default: hover), commanded to stay there."""
        w = np.full(NR, hover_speed(self.vehicle)) if omega is None else np.asarray(omega, float)
        self.t, self.omega = 0.0, w.copy()
        self._queue: list[tuple[float, np.ndarray]] = [(-np.inf, w.copy())]

    def pieces(self, t0: float, t1: float) -> list[tuple[np.ndarray, float]]:
        """(command, duration s) acting on the rotors over [t0, t1], in order."""
        out = []
        for j, (start, cmd) in enumerate(self._queue):
            end = self._queue[j + 1][0] if j + 1 < len(self._queue) else np.inf
            lo, hi = max(start, t0), min(end, t1)
            if hi > lo + 1e-12:
                out.append((cmd, hi - lo))
        return out

    def initial_state(self, x: np.ndarray, rotors: Optional[np.ndarray]) -> np.ndarray:
        """The OCP's initial state (16,): [x, omega] now (the plant's reported speeds, else
        the estimate), propagated over the delay with the commands in flight."""
        if rotors is not None:
            self.omega = np.asarray(rotors, float).copy()
        xa = np.concatenate([np.asarray(x, float), self.omega])
        for cmd, h in self.pieces(self.t, self.t + self.delay):
            xa = np.asarray(self._predict(xa, cmd, h)).ravel()
        return xa

    def commit(self, cmd: np.ndarray, dt: float) -> None:
        """Send cmd (4,) rad/s now; advance the clock and the estimate by dt s."""
        self._queue.append((self.t + self.delay, np.asarray(cmd, float).copy()))
        for c, h in self.pieces(self.t, self.t + dt):
            self.omega = lagged_speeds(self.omega, c, decay(h, self.tau))
        self.t += dt
        while len(self._queue) > 1 and self._queue[1][0] <= self.t:
            self._queue.pop(0)  # fully in the past


def delayed_reference(xref: np.ndarray, dt: float, delay: float) -> np.ndarray:
    """xref (N+1, nx) at t + k dt -> the same rows at t + delay + k dt (linear interpolation,
    the last row extrapolated along the last interval)."""
    if delay == 0.0:
        return xref
    n = len(xref) - 1
    s = np.arange(n + 1) + delay / dt  # fractional row index of each new row
    i = np.minimum(np.floor(s).astype(int), n - 1)
    frac = (s - i)[:, None]
    return xref[i] + frac * (xref[i + 1] - xref[i])
