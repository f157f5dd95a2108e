"""RotorPy's Crazyflie as the true plant, flown by RotorPy's SE(3) controller (Mellinger & Kumar).

RotorPy (UPenn, MIT licence) supplies the vehicle dynamics (rigid body, first-order motor
dynamics, rotor drag, induced inflow, parasitic drag, translational lift, flapping moment)
with the Crazyflie 2.0 parameters in ``rotorpy.vehicles.crazyflie_params`` and the
geometric controller ``rotorpy.controllers.quadrotor_control.SE3Control``. This module
only integrates them: each inner-loop period the controller turns the set-point (position,
velocity and the MPC's acceleration command as feed-forward) into motor-speed commands,
which are held while RotorPy's state derivative is integrated with classical RK4 (RotorPy's
own ``step`` calls ``solve_ivp`` each period: ~2x slower for the same result, tested).

``engine="compiled"`` (default) runs that same period (controller, clip, RK4, renormalise) as
one compiled CasADi function transcribed from RotorPy (:mod:`.rotorpy_compiled`), without
RotorPy's per-call Python and scipy ``Rotation`` overhead; ``engine="rotorpy"`` calls
RotorPy's objects (the reference the compiled step is tested against).
"""

from __future__ import annotations

import copy
import json
from typing import ClassVar, Optional, Sequence

import numpy as np

from knode_bench.codegen import BuildMemo
from knode_bench.config.checks import (boolean, declare, enforce, field_value, list_of,
                                       non_negative, one_of, positive)
from knode_bench.plants.base import (ESTIMATE_POS, SETPOINT_ACC, SETPOINT_POS, SetPoint,
                                      step_each)
from knode_bench.plants.lab import Lab

_INNER = BuildMemo(4)  # compiled inner periods of this process (~60 ms to build each)
ROTORPY_STATE_KEYS = ("x", "v", "q", "w", "wind", "rotor_speeds")
ENGINES = ("compiled", "rotorpy")


@declare(inner_rate_hz=positive("Hz"), aero=boolean(),
         kp_pos=list_of(non_negative("1/s^2"), length=3),
         kd_pos=list_of(non_negative("1/s"), length=3), engine=one_of(*ENGINES))
class RotorPyPlant:
    """RotorPy Multirotor (Crazyflie) + SE3Control, stepped at ``inner_rate_hz``.

    Args:
        inner_rate_hz: rate of the geometric controller and of the plant's zero-order hold
            of motor commands, Hz (Crazyflie firmware loop ~500 Hz).
        aero: RotorPy's aerodynamic wrench on (rotor drag, induced inflow, parasitic drag,
            translational lift, flapping; the last three are zero in the Crazyflie file).
        param_overrides: entries of RotorPy's ``quad_params`` to replace in the *vehicle*
            (units as there); the on-board controller keeps the file's values (its model of
            the vehicle), so e.g. ``mass: 0.032`` is a Crazyflie carrying mocap markers.
        kp_pos, kd_pos: position/velocity gains of the geometric controller on the error to
            the set-point, 1/s^2 and 1/s per axis (RotorPy's defaults); zero gains give a
            pure acceleration-command interface.
        engine: "compiled" (the inner period as one compiled function transcribed from
            RotorPy; default) or "rotorpy" (RotorPy's own Python objects; the reference).
        lab: what a real lab adds (:class:`~knode_bench.plants.lab.Lab`: thrust spread and
            battery, trim bias, wind, motor noise, radio delay, on-board estimate); None or a
            lab that adds nothing: RotorPy as it is. Needs the compiled engine.
        name: recorded in every result row.
    """

    interface: ClassVar[str] = "setpoint"

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """param_overrides names entries of RotorPy's Crazyflie parameters."""
        from rotorpy.vehicles.crazyflie_params import quad_params

        unknown = sorted(set(field_value(node, "param_overrides") or {}) - set(quad_params))
        if unknown:
            return (f"param_overrides={unknown} is invalid; allowed: keys of RotorPy's "
                    f"quad_params: {', '.join(sorted(quad_params))}")
        lab, engine = field_value(node, "lab"), field_value(node, "engine")
        if lab is not None and engine not in (None, "compiled") and field_value(
                lab, "name") not in (None, Lab().name):
            return (f"engine={engine} is invalid with a lab ({field_value(lab, 'name')}); "
                    "allowed: compiled (or plant/lab=ideal)")
        return None

    def __init__(self, inner_rate_hz: float = 490.0, aero: bool = True,
                 param_overrides: Optional[dict] = None,
                 kp_pos: Sequence[float] = (6.5, 6.5, 15.0),
                 kd_pos: Sequence[float] = (4.0, 4.0, 9.0), engine: str = "compiled",
                 lab: Optional[Lab] = None, name: str = "rotorpy") -> None:
        from rotorpy.controllers.quadrotor_control import SE3Control
        from rotorpy.vehicles.crazyflie_params import quad_params
        from rotorpy.vehicles.multirotor import Multirotor

        self.inner_rate_hz, self.aero, self.param_overrides = inner_rate_hz, aero, param_overrides
        self.kp_pos, self.kd_pos, self.engine = kp_pos, kd_pos, engine
        enforce(self, "plant")
        params = copy.deepcopy(quad_params)
        self.controller = SE3Control(copy.deepcopy(params))
        params.update(param_overrides or {})
        self.params = params
        self.vehicle = Multirotor(params, control_abstraction="cmd_motor_speeds", aero=aero)
        self.controller.kp_pos = np.asarray(kp_pos, dtype=float)
        self.controller.kd_pos = np.asarray(kd_pos, dtype=float)
        self.sample_dt = 1.0 / float(inner_rate_hz)  # s
        self.aero, self.name = bool(aero), name
        self.gravity = float(self.vehicle.g)  # m/s^2
        self.hover_rotor_speed = float(np.sqrt(params["mass"] * self.gravity
                                               / (params["num_rotors"] * params["k_eta"])))
        self.t = 0.0
        self._s = np.zeros(20)
        self._inner = None  # the compiled inner period, built on the first step
        self._periods: dict = {}  # compiled runs of k inner periods, built on first use
        self.lab = None if lab is None or lab.adds_nothing else lab
        if self.lab is not None and engine != "compiled":
            raise ValueError(f"plant.engine={engine} is invalid with plant.lab={self.lab.name}; "
                             "allowed: compiled")
        self.run = None if self.lab is None else self.lab.conditions(None)
        self._integral = np.zeros(3)  # the firmware's position integrator (Lab), m s

    # --- state -----------------------------------------------------------------------
    @property
    def onboard_estimate(self) -> bool:
        """Whether :meth:`step_periods` takes the on-board estimate (plants.base.ESTIMATE)."""
        return self.lab is not None and bool(self.lab.onboard_estimate)

    def radio_delay(self) -> float:
        """The next command packet's delay from base station to vehicle, s (0: no lab)."""
        return 0.0 if self.run is None else self.run.radio_delay()

    def reset(self, pos: np.ndarray, rng: Optional[np.random.Generator] = None) -> None:
        """Hover at pos (m): level, at rest, rotors at hover speed; t = 0. With a lab, the
        run's conditions are drawn from ``rng`` (None: at their means, without noise)."""
        if self.lab is not None:
            self.run = self.lab.conditions(rng)
        self._integral = np.zeros(3)
        state = {"x": np.asarray(pos, float), "v": np.zeros(3), "q": np.array([0.0, 0, 0, 1]),
                 "w": np.zeros(3), "wind": np.zeros(3),
                 "rotor_speeds": np.full(4, self.hover_rotor_speed)}
        self._s = self.vehicle._pack_state(state)
        self.t = 0.0

    @property
    def state(self) -> dict:
        """RotorPy's state dict (copies): x m, v m/s, q [i,j,k,w], w rad/s, rotor_speeds rad/s."""
        return {k: np.array(v) for k, v in self.vehicle._unpack_state(self._s).items()}

    @property
    def position(self) -> np.ndarray:
        return self._s[0:3].copy()

    @property
    def velocity(self) -> np.ndarray:
        return self._s[3:6].copy()

    @property
    def quaternion(self) -> np.ndarray:
        """Attitude [qx, qy, qz, qw] (scalar last, RotorPy's convention)."""
        return self._s[6:10].copy()

    @property
    def body_rates(self) -> np.ndarray:
        return self._s[10:13].copy()

    # --- dynamics ----------------------------------------------------------------------
    def motor_command(self, setpoint: SetPoint) -> np.ndarray:
        """SE3Control's motor-speed command (4,) rad/s for the set-point, clipped to limits."""
        flat = {"x": setpoint.pos, "x_dot": setpoint.vel, "x_ddot": setpoint.acc,
                "x_dddot": np.zeros(3), "x_ddddot": np.zeros(3), "yaw": setpoint.yaw,
                "yaw_dot": 0.0}
        cmd = self.controller.update(self.t, self.state, flat)["cmd_motor_speeds"]
        return np.clip(cmd, self.vehicle.rotor_speed_min, self.vehicle.rotor_speed_max)

    def step(self, setpoint: SetPoint) -> None:
        """One inner-loop period: controller update, then RK4 of RotorPy's ODE over sample_dt."""
        if self.lab is not None:
            row = np.concatenate([setpoint.pos, setpoint.vel, setpoint.acc, [setpoint.yaw],
                                  self._s[0:6]])
            if self.step_periods(row[None, :])[2]:
                raise RuntimeError(f"RotorPy state became non-finite at t={self.t:.3f}s")
            return
        if self.engine == "compiled":
            if self._inner is None:
                self._inner = _INNER.get(self._inner_key(), self._build_inner)
            sp = np.concatenate([setpoint.pos, setpoint.vel, setpoint.acc, [setpoint.yaw]])
            s = self._inner(self._s, sp)[0].reshape(-1)
        else:
            s = self._rotorpy_step(setpoint)
        if not np.isfinite(s).all():
            raise RuntimeError(f"RotorPy state became non-finite at t={self.t:.3f}s")
        self._s, self.t = s, self.t + self.sample_dt

    def step_periods(self, setpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
        """Several inner periods (``plants.base.step_periods``): with the compiled engine one
        native call for all of them, the numbers of :meth:`step` row by row (tested)."""
        sps = np.asarray(setpoints, dtype=float)
        if self.engine != "compiled" or len(sps) == 0:
            return step_each(self, sps)
        k = len(sps)
        fn = self._periods.get(k)
        if fn is None:
            fn = self._periods[k] = _INNER.get(f"{self._inner_key()}|x{k}",
                                               lambda: self._build_periods(k))
        states = fn(self._s, (sps if self.lab is None else self._lab_rows(sps)).T)[0]  # (20, k)
        finite = np.isfinite(states).all(axis=0)
        done = k if finite.all() else int(np.argmin(finite))
        times = np.empty(done)
        for j in range(done):
            self.t = self.t + self.sample_dt
            times[j] = self.t
        if done:
            self._s = np.ascontiguousarray(states[:, done - 1])
        return times, states[0:3, :done].T.copy(), done < k

    def _lab_rows(self, sps: np.ndarray) -> np.ndarray:
        """The lab's input rows (k, LAB_ROW) of k periods from now: set-points (k, 10) and the
        on-board estimate (the ESTIMATE columns of ``sps``, if it acts on one), the
        run's wind, motor noise and thrust factor at each period's start."""
        from knode_bench.plants import rotorpy_compiled as rc

        k = len(sps)
        t = self.t + self.sample_dt * np.arange(k)
        rows = np.zeros((k, rc.LAB_ROW))
        rows[:, 0:rc.SETPOINT] = sps[:, 0:rc.SETPOINT]
        if self.onboard_estimate:  # otherwise the controller reads the true state
            rows[:, rc.LAB_ESTIMATE] = sps[:, rc.LAB_ESTIMATE]
        rows[:, rc.LAB_WIND] = self.run.wind(t)
        rows[:, rc.LAB_NOISE] = self.run.motor_noise(k)
        rows[:, rc.LAB_THRUST] = self.run.thrust_factor(t)
        if self.lab.integrates:
            rows[:, SETPOINT_ACC] += self._integrate(sps[:, SETPOINT_POS] - sps[:, ESTIMATE_POS])
        return rows

    def _integrate(self, errors: np.ndarray) -> np.ndarray:
        """The firmware's position integrator over k periods: set-point minus estimated
        position errors (k, 3) m in, the acceleration it adds to each period's set-point
        (k, 3) m/s^2 out (integrated, then clipped, then used, as the firmware's loop):
        its force (N) over the on-board controller's mass."""
        gain = np.asarray(self.lab.integrator_gain, dtype=float) / float(self.controller.mass)
        limit = np.asarray(self.lab.integrator_limit, dtype=float)
        out = np.empty_like(errors)
        for j, err in enumerate(errors):
            self._integral = np.clip(self._integral + err * self.sample_dt, -limit, limit)
            out[j] = gain * self._integral
        return out

    def _build_periods(self, k: int):
        from knode_bench.plants import rotorpy_compiled as rc

        if self.lab is not None:
            fn = rc.lab_function(self.vehicle, self.controller, self.sample_dt,
                                 self.lab.motor_factors(), self.lab.trim_rotation(),
                                 self.onboard_estimate)
            return rc.chained(fn, rc.LAB_ROW, k, "rows")
        return rc.inner_periods(self.vehicle, self.controller, self.sample_dt, k)

    def _inner_key(self) -> str:
        """What the compiled inner period is built from: the vehicle's parameters (with
        overrides), the controller's gains (its other numbers are the file's), the period."""
        lab = {} if self.lab is None else {"lab": self.lab.describe()}
        return json.dumps({"params": self.params, "aero": self.aero,
                           "kp_pos": self.controller.kp_pos, "kd_pos": self.controller.kd_pos,
                           "dt": float(self.sample_dt).hex(), **lab}, sort_keys=True,
                          default=lambda v: v.tolist() if hasattr(v, "tolist") else repr(v))

    def _build_inner(self):
        from knode_bench.plants.rotorpy_compiled import inner_step

        return inner_step(self.vehicle, self.controller, self.sample_dt)

    def _rotorpy_step(self, setpoint: SetPoint) -> np.ndarray:
        cmd = self.motor_command(setpoint)
        f = lambda s: self.vehicle._s_dot_fn(0.0, s, cmd)  # noqa: E731
        h, s = self.sample_dt, self._s
        k1 = f(s)
        k2 = f(s + 0.5 * h * k1)
        k3 = f(s + 0.5 * h * k2)
        k4 = f(s + h * k3)
        s = s + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        s[6:10] = s[6:10] / np.linalg.norm(s[6:10])  # as RotorPy's step: renormalise q
        return s

    def describe(self) -> dict:
        """The aerodynamic effects and their values, for the records and docs/physical_analog.md."""
        keys = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_h", "k_flap", "tau_m", "mass")
        return {"aero": self.aero, **{k: float(self.params[k]) for k in keys},
                "inner_rate_hz": 1.0 / self.sample_dt,
                "kp_pos": self.controller.kp_pos.tolist(),
                "kd_pos": self.controller.kd_pos.tolist(), "engine": self.engine,
                **({} if self.lab is None else {"lab": self.lab.describe()})}
