"""Simulated true plant: nominal dynamics plus translational drag, integrated with RK45.

``integrator="compiled"`` (default) runs scipy's RK45 algorithm as generated C on the
CasADi form of the same physics (:mod:`knode_bench.integrators.rk45`): one call per
segment instead of one Python call per right-hand side, equal to ``solve_ivp`` to rounding
(tested on full flights). ``integrator="scipy"`` calls ``solve_ivp`` itself (the reference;
also used when no C compiler is available).
"""

from __future__ import annotations

import functools
import hashlib
from typing import ClassVar, Optional

import casadi as ca
import numpy as np

from knode_bench.config.checks import declare, enforce, non_negative, one_of, optional, positive
from knode_bench.integrators import rk45
from knode_bench.physics import layout
from knode_bench.physics.dynamics import plant_xdot
from knode_bench.physics.motors import motor_xdot, rotor_wrench, speeds_for_wrench
from knode_bench.physics.ops import MATH
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.plants.base import PlantSegment


INTEGRATORS = ("compiled", "scipy")


@functools.lru_cache(maxsize=16)
def compiled_integrator(vehicle: VehicleParams, drag: Optional[DragParams],
                        mismatch: Optional[RotationalMismatch] = None
                        ) -> Optional[rk45.CompiledRK45]:
    """The compiled RK45 of plant_xdot for this vehicle, drag and rotational mismatch (None
    without a compiler); built once per process and once per machine (code cache)."""
    key = (vehicle, drag) if mismatch is None or mismatch.identity else (vehicle, drag, mismatch)
    tag = hashlib.sha256(repr(key).encode()).hexdigest()[:10]
    x, u = ca.SX.sym("x", layout.NX), ca.SX.sym("u", layout.NU)
    rhs = ca.Function(f"plant_xdot_{tag}", [x, u],
                      [plant_xdot(x, u, vehicle, drag, mismatch=mismatch)])
    return rk45.load(rhs)


def motor_plant_xdot(xa, cmd, vehicle: VehicleParams, drag: Optional[DragParams],
                     mismatch: Optional[RotationalMismatch], motor_tau: float):
    """d/dt [x (12), omega (4)] of the plant with first-order rotors (physics.motors): the
    rigid body driven by the wrench of the actual speeds omega, omega lagging cmd (rad/s).
    numpy (16,) or CasADi columns."""
    x, w = xa[: layout.NX], xa[layout.NX:]
    xdot = plant_xdot(x, rotor_wrench(w, vehicle), vehicle, drag, mismatch=mismatch)
    lag = motor_xdot(w, cmd, motor_tau)
    return np.concatenate([xdot, lag]) if isinstance(xa, np.ndarray) else ca.vertcat(xdot, lag)


@functools.lru_cache(maxsize=16)
def compiled_motor_integrator(vehicle: VehicleParams, drag: Optional[DragParams],
                              mismatch: Optional[RotationalMismatch],
                              motor_tau: float) -> Optional[rk45.CompiledRK45]:
    """The compiled RK45 of :func:`motor_plant_xdot` (16 states, the rotor commands as its
    input); None without a compiler."""
    tag = hashlib.sha256(repr((vehicle, drag, mismatch, float(motor_tau).hex())).encode()
                         ).hexdigest()[:10]
    xa, cmd = ca.SX.sym("xa", layout.NX + 4), ca.SX.sym("cmd", 4)
    rhs = ca.Function(f"plant_motor_xdot_{tag}", [xa, cmd],
                      [motor_plant_xdot(xa, cmd, vehicle, drag, mismatch, motor_tau)])
    return rk45.load(rhs)


@declare(sample_dt=positive("s"), rtol=positive("1"), atol=positive("state units"),
         integrator=one_of(*INTEGRATORS), motor_tau=optional(positive("s")),
         motor_delay=non_negative("s"))
class SimulatedPlant:
    """The paper's simulated quadrotor (Sec. IV-A): RK45 with outputs every ``sample_dt``.

    Args:
        vehicle: rigid-body parameters.
        drag: drag of the true plant; None gives a drag-free plant (= the nominal model).
        sample_dt: sampling interval of the recorded states, s (paper: 2 ms).
        rtol, atol: RK45 tolerances.
        integrator: "compiled" (scipy's RK45 as generated C; default) or "scipy"
            (``solve_ivp`` with a Python right-hand side; the reference).
        mismatch: the true vehicle's rotational differences from ``vehicle`` (#16:
            inertia, centre of mass, motor gains); None: none.
        motor_tau: s, first-order rotors (physics.motors): the input becomes the command
            whose settled wrench it is, the rotors lag it with this time constant, and
            every segment reports the rotor speeds. None (default): no motors, the input
            acts at once (the paper's plant).
        motor_delay: s, a pure delay between a command and the rotors (with motor_tau;
            a multiple of sample_dt). Not imu_lag, the real-flight importer's alignment.
    """

    interface: ClassVar[str] = "sampled"
    # stateless without motors (advance is a pure function): one object may serve many
    # jobs; with motors it holds the rotors' state through a flight
    reusable = staticmethod(lambda node: node.get("motor_tau") is None)

    def __init__(self, vehicle: VehicleParams, drag: Optional[DragParams] = None,
                 sample_dt: float = 0.002, rtol: float = 1e-8, atol: float = 1e-10,
                 integrator: str = "compiled", name: str = "sim",
                 mismatch: Optional[RotationalMismatch] = None,
                 motor_tau: Optional[float] = None, motor_delay: float = 0.0) -> None:
        self.vehicle, self.drag, self.sample_dt = vehicle, drag, float(sample_dt)
        self.mismatch = mismatch
        self.rtol, self.atol, self.name = rtol, atol, name
        self.integrator = integrator
        self.motor_tau, self.motor_delay = motor_tau, float(motor_delay)
        enforce(self, "plant")
        self._delay_samples = int(round(self.motor_delay / self.sample_dt))
        if abs(self._delay_samples * self.sample_dt - self.motor_delay) > 1e-9:
            raise ValueError(f"plant.motor_delay={motor_delay} is invalid; allowed: a multiple "
                             f"of plant.sample_dt={sample_dt} s")
        self._last: Optional[tuple] = None  # (t, x, omega, command acting) at the end

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """True state derivative (batched numpy), for diagnostics and data labels."""
        return plant_xdot(x, u, self.vehicle, self.drag, mismatch=self.mismatch)

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray, duration: float) -> PlantSegment:
        """Hold u over [t0, t0 + duration] and return the samples at sample_dt after t0."""
        if self.motor_tau is not None:
            return self._advance_motors(t0, x0, u, duration)
        n = max(1, int(round(duration / self.sample_dt)))
        t_eval = t0 + self.sample_dt * np.arange(1, n + 1)
        u = np.asarray(u, dtype=float)
        vehicle, drag, mismatch = self.vehicle, self.drag, self.mismatch
        fast = (compiled_integrator(vehicle, drag, mismatch) if self.integrator == "compiled"
                else None)
        if fast is not None:
            x = fast.solve(t0, np.asarray(x0, dtype=float), u, t_eval, self.rtol, self.atol)
            return PlantSegment(t=t_eval, x=x)

        def rhs(_t: float, x: np.ndarray) -> np.ndarray:
            return plant_xdot(x, u, vehicle, drag, MATH, mismatch=mismatch)

        from scipy.integrate import solve_ivp  # the reference path only (~1 s to import)

        sol = solve_ivp(rhs, (t0, t_eval[-1]), np.asarray(x0, dtype=float), method="RK45",
                        t_eval=t_eval, rtol=self.rtol, atol=self.atol)
        if not sol.success:
            raise RuntimeError(f"plant integration failed at t={t0:.3f}s: {sol.message}")
        return PlantSegment(t=sol.t, x=sol.y.T)

    def _advance_motors(self, t0: float, x0: np.ndarray, u: np.ndarray,
                        duration: float) -> PlantSegment:
        """advance with first-order rotors: u's rotor command (physics.motors.speeds_for_wrench)
        reaches the rotors motor_delay s after t0 (until then the previous command acts);
        a flight continues from the rotors' state where the last segment ended, a new one
        starts with them settled at the first command."""
        n = max(1, int(round(duration / self.sample_dt)))
        cmd = speeds_for_wrench(u, self.vehicle)
        x0 = np.asarray(x0, dtype=float)
        last = self._last
        if last is not None and abs(last[0] - t0) < 1e-9 and np.array_equal(last[1], x0):
            xa, acting = np.concatenate([x0, last[2]]), last[3]
        else:
            xa, acting = np.concatenate([x0, cmd]), cmd
        fast = (compiled_motor_integrator(self.vehicle, self.drag, self.mismatch,
                                          float(self.motor_tau))
                if self.integrator == "compiled" else None)
        k_old = min(self._delay_samples, n)
        times, states, t_start = [], [], t0
        for command, k in ((acting, k_old), (cmd, n - k_old)):
            if k == 0:
                continue
            t_eval = t_start + self.sample_dt * np.arange(1, k + 1)
            xs = self._solve_motors(fast, t_start, xa, command, t_eval)
            times.append(t_eval)
            states.append(xs)
            xa, t_start = xs[-1], t_eval[-1]
        t, xs = np.concatenate(times), np.vstack(states)
        self._last = (float(t[-1]), xs[-1, : layout.NX].copy(), xs[-1, layout.NX:].copy(), cmd)
        return PlantSegment(t=t, x=xs[:, : layout.NX], rotors=xs[:, layout.NX:])

    def _solve_motors(self, fast, t0: float, xa: np.ndarray, cmd: np.ndarray,
                      t_eval: np.ndarray) -> np.ndarray:
        if fast is not None:
            return fast.solve(t0, xa, cmd, t_eval, self.rtol, self.atol)
        from scipy.integrate import solve_ivp

        args = (self.vehicle, self.drag, self.mismatch, float(self.motor_tau))
        sol = solve_ivp(lambda _t, s: motor_plant_xdot(s, cmd, *args), (t0, t_eval[-1]), xa,
                        method="RK45", t_eval=t_eval, rtol=self.rtol, atol=self.atol)
        if not sol.success:
            raise RuntimeError(f"plant integration failed at t={t0:.3f}s: {sol.message}")
        return sol.y.T

    def describe(self) -> dict:
        """The drag of the true plant and the integrator, for the records."""
        return {"drag": None if self.drag is None else vars(self.drag).copy(),
                "mismatch": None if self.mismatch is None else vars(self.mismatch).copy(),
                "sample_dt": self.sample_dt, "rtol": self.rtol, "atol": self.atol,
                "integrator": self.integrator, "motor_tau": self.motor_tau,
                "motor_delay": self.motor_delay}
