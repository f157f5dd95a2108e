"""What the real flights say about the vehicle: thrust coefficient, torque model, yaw inertia
and the motors' lag, fitted per flight on an imported flight log v2.

* :func:`thrust_fit`: k_thrust [N/(rad/s)^2] by least squares of m a_z (the IMU's body-z
  specific force) on sum Omega^2 through the origin, and again from the velocity: m times
  the body-z component of dv/dt + g e_z (dv/dt by central differences); R^2 of each.
* :func:`torque_r2`: per axis, R^2 of the mixer's torque against J omega_dot + omega x J
  omega, with omega_dot by central differences over +-1 sample (repeated rows filled first);
  no fitted gain: the model as given. Also for another yaw inertia (RotorPy's Izz).
* :func:`motor_fit`: motor command -> rotor speed. A static map Omega_ss = a + b c v + d (c
  v)^2 of command c [0-1] times battery voltage v [V], then a first-order lag (exact
  discretisation, alpha = exp(-dt / tau)) and a pure delay (samples), by grid search; idle
  (c <= 0.16) and saturated (c >= 0.999) samples are left out of the scores. This is the
  motors' own lag (``motor_tau``, ``motor_delay``), not the import's ``imu_lag``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from knode_bench.physics.layout import QUATERNION_LAYOUT
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.quaternion import quat_to_rotation, rotor_wrench
from knode_bench.plants.nanodrone import fill_repeats, shift
from knode_bench.records.flight_log import MOTOR_COMMANDS, ROTOR_SPEEDS, log_meta

STATE = QUATERNION_LAYOUT.state  # a v2 log's state columns, in the layout's order
IDLE_CMD = 0.16  # 1: commands at or below this are the motors' idle (0.153)
SATURATED_CMD = 0.999  # 1
# yaw inertias [kg*m^2] the torque fit compares: the benchmark's and RotorPy's
# crazyfliebrushless file's (the vehicle file takes the better fit: docs/real_flights.md)
JZZ_CANDIDATES = {"benchmark": 3.2347e-6, "rotorpy": 5.9e-5}
TAUS = np.round(np.arange(0.005, 0.1001, 0.005), 3)  # s, the motor time constants searched
DELAYS = tuple(range(0, 6))  # samples of pure delay searched


@dataclass(frozen=True)
class MotorFit:
    tau: float  # s
    delay: int  # samples
    r2: float  # 1, of the lagged model's rotor speeds (mean over the four motors)
    r2_static: float  # 1, of the static map alone (no lag)


def _r2(y: np.ndarray, pred: np.ndarray) -> float:
    ss = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - pred) ** 2)) / ss if ss > 0 else float("nan")


def _states(log: pd.DataFrame) -> np.ndarray:
    x = log[list(STATE)].to_numpy(float)
    rep = log["state_repeat"].to_numpy(bool) if "state_repeat" in log else np.zeros(len(x), bool)
    return fill_repeats(x, rep)


def _central(v: np.ndarray, dt: float) -> np.ndarray:
    """Central differences (rows 1..N-2; the ends one-sided)."""
    return np.gradient(v, dt, axis=0)


def thrust_fit(log: pd.DataFrame, accel_z: np.ndarray, mass: float, dt: float,
               gravity: float = 9.81) -> dict[str, float]:
    """{k_imu, r2_imu, k_dv, r2_dv}: the thrust coefficient [N/(rad/s)^2] that best maps
    sum Omega^2 to the IMU's specific force (m a_z) and to the velocity change."""
    s = np.sum(log[list(ROTOR_SPEEDS)].to_numpy(float) ** 2, axis=1)
    f_imu = mass * np.asarray(accel_z, float)
    x = _states(log)
    acc = _central(x[:, 3:6], dt)
    acc[:, 2] += gravity
    R = np.array(quat_to_rotation(*(x[:, 6 + i] for i in range(4))), float)  # (3, 3, N)
    f_dv = mass * np.einsum("in,in->n", R[:, 2, :], acc.T)  # body z: R[:, 2] . a
    out = {}
    for name, f in (("imu", f_imu), ("dv", f_dv)):
        k = float(np.dot(s, f) / np.dot(s, s))
        out[f"k_{name}"], out[f"r2_{name}"] = k, _r2(f, k * s)
    return out


def torque_r2(log: pd.DataFrame, vehicle: VehicleParams, dt: float,
              jzz: float | None = None) -> tuple[float, float, float]:
    """Per-axis R^2 (x, y, z) of the mixer torque against J omega_dot + omega x J omega
    (omega_dot: central differences over +-1 sample); ``jzz`` replaces the vehicle's."""
    x = _states(log)
    w = x[:, 10:13]
    J = np.array([vehicle.Jxx, vehicle.Jyy, vehicle.Jzz if jzz is None else jzz])
    need = J * _central(w, dt) + np.cross(w, J * w)
    mixer = rotor_wrench(log[list(ROTOR_SPEEDS)].to_numpy(float), vehicle)[:, 1:]
    return tuple(_r2(need[:, i], mixer[:, i]) for i in range(3))


def motor_fit(log: pd.DataFrame, dt: float) -> MotorFit:
    """The command -> rotor speed fit of one flight (see the module text), on the rotor
    speeds as logged beside the commands: the import's imu_lag shift (an alignment to the
    IMU, log metadata) is undone first."""
    cmd = log[list(MOTOR_COMMANDS)].to_numpy(float)
    v = log["vbat"].to_numpy(float)[:, None]
    omega = shift(log[list(ROTOR_SPEEDS)].to_numpy(float), -int(log_meta(log).get("imu_lag", 0)))
    keep = (cmd > IDLE_CMD) & (cmd < SATURATED_CMD)
    cv = cmd * v
    # the static map, one for all four motors, on the kept samples
    A = np.stack([np.ones(keep.sum()), cv[keep], cv[keep] ** 2], axis=1)
    coef, *_ = np.linalg.lstsq(A, omega[keep], rcond=None)
    ss = coef[0] + coef[1] * cv + coef[2] * cv ** 2
    static = float(np.mean([_r2(omega[keep[:, i], i], ss[keep[:, i], i]) for i in range(4)]))
    best = MotorFit(0.0, 0, static, static)
    for d in DELAYS:
        shifted = np.vstack([np.repeat(ss[:1], d, axis=0), ss[:len(ss) - d]]) if d else ss
        for tau in TAUS:
            a = np.exp(-dt / tau)
            pred = np.stack([lfilter([1 - a], [1, -a], shifted[:, i],
                                     zi=[a * shifted[0, i]])[0] for i in range(4)], axis=1)
            r2 = float(np.mean([_r2(omega[keep[:, i], i], pred[keep[:, i], i])
                                for i in range(4)]))
            if r2 > best.r2:
                best = MotorFit(float(tau), int(d), r2, static)
    return best


def flight_fits(log: pd.DataFrame, accel_z: np.ndarray,
                vehicle: VehicleParams) -> dict[str, float]:
    """Every fit of one flight, as flat {name: value} facts (units in the names' docs)."""
    dt = float(np.median(np.diff(log["t"].to_numpy(float))))
    out = {f"thrust_{k}": v for k, v in thrust_fit(log, accel_z, vehicle.mass, dt,
                                                     vehicle.gravity).items()}
    for axis, r2 in zip("xyz", torque_r2(log, vehicle, dt)):
        out[f"torque_r2_{axis}"] = r2
    for name, jzz in JZZ_CANDIDATES.items():
        out[f"torque_r2_z_jzz_{name}"] = torque_r2(log, vehicle, dt, jzz=jzz)[2]
    fit = motor_fit(log, dt)
    out.update(motor_tau=fit.tau, motor_delay=float(fit.delay), motor_r2=fit.r2,
               motor_r2_static=fit.r2_static)
    return out
