"""RotorPy's Crazyflie flown directly by the 12-D MPC (#15, cross-plant): a sampled plant.

The MPC's input u = [thrust N, body moments N*m] becomes four motor-speed commands through
RotorPy's own allocation (its x rotor layout, yaw-moment coefficient ``k_m``: the vehicle's
``TM_to_f``, then omega = sqrt(f / k_eta), clipped to the rotor limits), held over the
interval while RotorPy's state derivative (rigid body, first-order motors with
``tau_m``, and with ``aero`` its rotor drag, induced inflow and parasitic drag) is
integrated with classical RK4 every ``sample_dt`` (the expressions of
:func:`knode_bench.plants.rotorpy_compiled.state_derivative`, tested there against
RotorPy's ``_s_dot_fn``). Nobody here wrote this plant's physics: models trained on our
simulated plant can be flown on it, and models trained on it compared.

The motors are state the 12-D vector does not hold: the plant keeps RotorPy's 20-D state
between calls and continues from it when ``advance`` starts where the last one ended (a
flight); any other start (a new flight) begins with the rotors at the first command's
speeds (motors settled). So the plant is stateful: one object per flight (not reusable).
"""

from __future__ import annotations

import copy
import hashlib
import json
from typing import ClassVar, Optional

import casadi as ca
import numpy as np

from knode_bench.codegen import BuildMemo, native
from knode_bench.config.checks import boolean, declare, enforce, one_of, positive
from knode_bench.physics import layout
from knode_bench.plants.base import PlantSegment

_STEPS = BuildMemo(4)  # compiled runs of k RK4 steps of this process
# RotorPy's vehicle files (rotorpy.vehicles.<name>_params): Crazyflie 2.0 and 2.1 Brushless
VEHICLE_FILES = ("crazyflie", "crazyfliebrushless")
ROTORS = slice(16, 20)  # rad/s, the rotor speeds in RotorPy's 20-D state (rotorpy_compiled.STATE)


def rotorpy_params(vehicle_file: str) -> dict:
    """A copy of RotorPy's ``quad_params`` of ``vehicle_file`` (one of VEHICLE_FILES)."""
    import importlib

    if vehicle_file not in VEHICLE_FILES:
        raise ValueError(f"plant.vehicle_file={vehicle_file} is invalid; allowed: "
                         f"{', '.join(VEHICLE_FILES)}")
    module = importlib.import_module(f"rotorpy.vehicles.{vehicle_file}_params")
    return copy.deepcopy(module.quad_params)


def quat_from_euler(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """[qx, qy, qz, qw] (..., 4) of R_B^W for Z-X-Y Euler angles (rad), as
    physics.rotations.rotation_body_to_world (R = Rz(psi) Rx(phi) Ry(theta))."""
    from scipy.spatial.transform import Rotation

    angles = np.stack(np.broadcast_arrays(psi, phi, theta), axis=-1)
    return Rotation.from_euler("ZXY", angles.reshape(-1, 3)).as_quat().reshape(
        angles.shape[:-1] + (4,))


def euler_from_quat(q: np.ndarray) -> np.ndarray:
    """Z-X-Y Euler angles [phi, theta, psi] (..., 3) rad of the attitude q [qx, qy, qz, qw]."""
    from scipy.spatial.transform import Rotation

    q = np.asarray(q, float)
    R = Rotation.from_quat(q.reshape(-1, 4)).as_matrix()
    phi = np.arcsin(np.clip(R[:, 2, 1], -1.0, 1.0))
    theta = np.arctan2(-R[:, 2, 0], R[:, 2, 2])
    psi = np.arctan2(-R[:, 0, 1], R[:, 1, 1])
    return np.stack([phi, theta, psi], axis=-1).reshape(q.shape[:-1] + (3,))


def steps_function(vehicle, h: float, n: int):
    """(s (20,), cmd (4,) rad/s) -> [states (20, n)]: n RK4 steps of h s of RotorPy's state
    derivative with cmd held, the quaternion renormalised after each (as RotorPy's step)."""
    from knode_bench.plants.rotorpy_compiled import STATE, held_step

    s, cmd = ca.SX.sym("s", STATE), ca.SX.sym("cmd", 4)
    one = ca.Function("rotorpy_motor_step", [s, cmd], [held_step(vehicle, s, cmd, h)])
    S, C = ca.MX.sym("s", STATE), ca.MX.sym("cmd", 4)
    states, x = [], S
    for _ in range(n):
        x = one(x, C)
        states.append(x)
    tag = hashlib.sha256(repr(one.serialize()).encode()).hexdigest()[:10]
    return native(ca.Function(f"rotorpy_motors_{tag}_x{n}", [S, C], [ca.horzcat(*states)]))


@declare(aero=boolean(), sample_dt=positive("s"), vehicle_file=one_of(*VEHICLE_FILES))
class RotorPyMotorPlant:
    """RotorPy Multirotor with motor-speed commands from the MPC's input.

    Args:
        aero: RotorPy's aerodynamic wrench on (rotor drag, induced inflow, parasitic drag).
        param_overrides: entries of RotorPy's ``quad_params`` to replace (units as there).
        sample_dt: s, the RK4 step and the interval of the returned samples (paper: 2 ms).
        name: recorded in every result row.
        vehicle_file: RotorPy's vehicle file, flown as shipped unless overridden:
            ``crazyflie`` (Crazyflie 2.0, tau_m 0.072 s) or ``crazyfliebrushless``
            (Crazyflie 2.1 Brushless, tau_m 0.05 s).

    Every segment reports the rotor speeds (PlantSegment.rotors): a motor-aware MPC reads
    them instead of propagating its own motor model.
    """

    interface: ClassVar[str] = "sampled"
    reusable = False  # holds the motors' state between the intervals of one flight

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        from knode_bench.plants.rotorpy import RotorPyPlant

        return RotorPyPlant.__config_cross__(node)

    def __init__(self, aero: bool = True, param_overrides: Optional[dict] = None,
                 sample_dt: float = 0.002, name: str = "rotorpy",
                 vehicle_file: str = "crazyflie") -> None:
        from rotorpy.vehicles.multirotor import Multirotor

        self.aero, self.param_overrides, self.sample_dt = aero, param_overrides, sample_dt
        self.vehicle_file = vehicle_file
        enforce(self, "plant")
        params = rotorpy_params(vehicle_file)
        params.update(param_overrides or {})
        self.params, self.name, self.sample_dt = params, name, float(sample_dt)
        self.vehicle = Multirotor(params, control_abstraction="cmd_motor_speeds",
                                  aero=bool(aero))
        self._last: Optional[tuple[float, np.ndarray, np.ndarray]] = None  # (t, x, s) at the end

    def motor_speeds(self, u: np.ndarray) -> np.ndarray:
        """Motor-speed commands (..., 4) rad/s for u (..., 4) [thrust N, moments N*m]:
        RotorPy's allocation, then clipped to the rotor limits."""
        f = np.asarray(u, float) @ np.asarray(self.vehicle.TM_to_f, float).T  # N per rotor
        w = np.sign(f) * np.sqrt(np.abs(f) / self.vehicle.k_eta)
        return np.clip(w, self.vehicle.rotor_speed_min, self.vehicle.rotor_speed_max)

    def full_state(self, x: np.ndarray, rotors: np.ndarray) -> np.ndarray:
        """RotorPy's 20-D state [pos, vel, q, body rates, wind 0, rotor speeds] of x (12,)."""
        x = np.asarray(x, float)
        q = quat_from_euler(*x[layout.EULER])
        return np.concatenate([x[layout.POS], x[layout.VEL], q, x[layout.OMEGA], np.zeros(3),
                               np.asarray(rotors, float)])

    def to_state(self, s: np.ndarray) -> np.ndarray:
        """The 12-D states (K, 12) of RotorPy states (K, 20)."""
        s = np.atleast_2d(s)
        return np.hstack([s[:, 0:3], s[:, 3:6], euler_from_quat(s[:, 6:10]), s[:, 10:13]])

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray, duration: float) -> PlantSegment:
        """Hold u over [t0, t0 + duration]; samples every sample_dt after t0."""
        n = max(1, int(round(duration / self.sample_dt)))
        cmd = self.motor_speeds(u)
        x0 = np.asarray(x0, float)
        last = self._last
        if last is not None and abs(last[0] - t0) < 1e-9 and np.array_equal(last[1], x0):
            s = last[2]
        else:  # a new flight: the motors settled at the first command
            s = self.full_state(x0, cmd)
        fn = _STEPS.get(self._key(n), lambda: steps_function(self.vehicle, self.sample_dt, n))
        states = np.asarray(fn(s, cmd)[0], float).T  # (n, 20)
        if not np.isfinite(states).all():
            raise RuntimeError(f"RotorPy state became non-finite at t={t0:.3f}s")
        t = t0 + self.sample_dt * np.arange(1, n + 1)
        x = self.to_state(states)
        self._last = (float(t[-1]), x[-1].copy(), states[-1].copy())
        return PlantSegment(t=t, x=x, rotors=states[:, ROTORS].copy())

    def _key(self, n: int) -> str:
        """What a compiled run of n steps is built from: the parameters, aero, step, n."""
        return json.dumps({"params": self.params, "aero": bool(self.aero),
                           "dt": float(self.sample_dt).hex(), "n": n}, sort_keys=True,
                          default=lambda v: v.tolist() if hasattr(v, "tolist") else repr(v))

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative (..., 12) with the motors settled at u's command (the flown
        derivative also carries the motors' lag, which the 12-D state does not hold)."""
        from knode_bench.physics.ops import MATH
        from knode_bench.physics.rotations import euler_rates

        x, u = np.asarray(x, float), np.asarray(u, float)
        flat_x = x.reshape(-1, layout.NX)
        flat_u = np.broadcast_to(u, x.shape[:-1] + (4,)).reshape(-1, 4)
        out = np.empty_like(flat_x)
        for k, (xk, uk) in enumerate(zip(flat_x, flat_u)):
            cmd = self.motor_speeds(uk)
            sd = self.vehicle._s_dot_fn(0.0, self.full_state(xk, cmd), cmd)
            phi, theta = xk[layout.EULER][0], xk[layout.EULER][1]
            eul = euler_rates(MATH, phi, theta, list(xk[layout.OMEGA]))
            out[k] = np.concatenate([sd[0:3], sd[3:6], np.asarray(eul, float), sd[10:13]])
        return out.reshape(x.shape)

    def describe(self) -> dict:
        """RotorPy's vehicle numbers that differ from our Crazyflie, for the records."""
        keys = ("mass", "Ixx", "Iyy", "Izz", "k_eta", "k_m", "k_d", "k_z", "tau_m",
                "rotor_speed_max")
        return {"aero": bool(self.aero), "sample_dt": self.sample_dt,
                "vehicle_file": self.vehicle_file,
                **{k: float(self.params[k]) for k in keys},
                "rotor_radius_m": float(np.linalg.norm(self.params["rotor_pos"]["r1"]))}
