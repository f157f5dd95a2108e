"""The cascade in closed loop: MPC at the mocap rate over the on-board controller and plant.

Per motion-capture frame (period T = 1 / mocap.rate_hz):
  1. the mocap captures the true pose and delivers a (noisy, delayed) frame;
  2. the MPC solves from x = [frame position, estimated velocity] for the reference over
     its horizon (inputs regularised towards the path's acceleration) and returns an
     acceleration command a (m/s^2) and its plan;
  3. on board, for T / plant.sample_dt inner periods, the geometric controller tracks the
     plan's position/velocity (interpolated between its first two nodes) with a as the
     feed-forward acceleration, and the plant integrates (``plants.base.step_periods``).
With a lab on the plant (``plants/lab.py``), each frame's plan, command and pose reach the
vehicle over a radio link after the plant's ``radio_delay()``; until then the vehicle follows
the last packet that arrived, along its plan, and (with ``plant.onboard_estimate``) its
on-board controller acts on that packet's pose extrapolated with its velocity estimate.
Every frame is written as one flight-log row (``records/flight_log.py``) plus the
simulator's truth.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import pandas as pd

from knode_bench.control.mpc import MPC
from knode_bench.physics.layout import T_POS, T_VEL, TRANSLATIONAL_LAYOUT
from knode_bench.plants.base import ESTIMATE, SETPOINT_COLUMNS, SetpointPlant, step_periods
from knode_bench.records import flight_log as logs
from knode_bench.sensors.mocap import MotionCapture
from knode_bench.trajectories.base import Reference


# the log's numeric columns, in order (flight-log schema, then the simulator's truth)
NUMERIC = ("t", *logs.POSITION, *logs.ATTITUDE, *logs.VELOCITY, *logs.BODY_RATES,
           *logs.COMMAND, *(f"true_{c}" for c in logs.POSITION + logs.VELOCITY),
           *(f"ref_{c}" for c in logs.POSITION + logs.VELOCITY), "solve_time_ms")


@dataclass
class CascadeFlight:
    """One flight: per-frame log (flight-log schema + true_* columns) and dense truth.

    log: one row per MPC update (K rows) with solve records (solve_time_ms, iterations,
    status, success, fallback); t_dense (M,), pos_dense (M, 3) true positions at the plant
    rate and pos_ref_dense (M, 3); wall_time s; diverged: stopped early.
    """

    log: pd.DataFrame
    t_dense: np.ndarray
    pos_dense: np.ndarray
    pos_ref_dense: np.ndarray
    wall_time: float
    diverged: bool = False


def translational_reference(reference: Reference, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference states (K, 6) (position, velocity) and accelerations (K, 3) at times t."""
    s = reference.sample(np.asarray(t, dtype=float))
    xr = np.zeros((len(s.t), TRANSLATIONAL_LAYOUT.nx))
    xr[:, T_POS], xr[:, T_VEL] = s.pos, s.vel
    return xr, s.acc


def inner_periods(mocap: MotionCapture, plant: SetpointPlant) -> int:
    """Inner-loop periods per mocap frame; the two rates must be commensurate."""
    ratio = mocap.period / plant.sample_dt
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        raise ValueError(f"plant.inner_rate_hz={1 / plant.sample_dt:g} is invalid; allowed: a "
                         f"multiple of mocap.rate_hz={mocap.rate_hz:g}")
    return int(round(ratio))


@dataclass(frozen=True)
class Packet:
    """What the base station sends for one frame: sent at ``t_sent`` s, arriving at
    ``t_arrive`` s; the plan (N+1, 6) from t_sent on, the command u (3,) m/s^2, the frame's
    pose pos (3,) m captured at ``t_capture`` s and its velocity estimate vel (3,) m/s."""

    t_sent: float
    t_arrive: float
    plan: np.ndarray
    u: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    t_capture: float


def link_setpoints(packets: list[Packet], t: np.ndarray, period: float,
                   onboard_estimate: bool) -> np.ndarray:
    """Set-points (k, 10) (with the on-board estimate: (k, 16), its position m and velocity m/s
    in the ESTIMATE columns) at the inner periods' start times t (k,) s: for each, the latest-sent
    packet that has arrived, its plan interpolated at (t - t_sent) / period nodes, its
    command as feed-forward, yaw 0. ``packets[0]`` must have arrived before t[0]."""
    out = np.zeros((len(t), ESTIMATE.stop if onboard_estimate else len(SETPOINT_COLUMNS)))
    for j, tj in enumerate(t):
        p = max((q for q in packets if q.t_arrive <= tj), key=lambda q: q.t_sent)
        tau = (tj - p.t_sent) / period
        i = min(int(np.floor(tau)), len(p.plan) - 2)
        w = tau - i
        node = (1.0 - w) * p.plan[i] + w * p.plan[i + 1]
        out[j, 0:3], out[j, 3:6], out[j, 6:9] = node[T_POS], node[T_VEL], p.u
        if onboard_estimate:
            out[j, ESTIMATE] = np.concatenate([p.pos + p.vel * (tj - p.t_capture), p.vel])
    return out


def _live(packets: list[Packet], t: float) -> list[Packet]:
    """The packets that still matter at t s: the latest-sent of those arrived, and those
    still on the way."""
    arrived = [p for p in packets if p.t_arrive <= t]
    return ([max(arrived, key=lambda p: p.t_sent)] if arrived else []) + [
        p for p in packets if p.t_arrive > t]


def fly_cascade(plant: SetpointPlant, mocap: MotionCapture, mpc: MPC, reference: Reference,
                duration: float, rng: np.random.Generator,
                progress: Optional[Callable[[int, int], None]] = None,
                divergence_m: float = 2.0, mean_conditions: bool = False) -> CascadeFlight:
    """Fly ``reference`` for ``duration`` s from hover at its start; never raises on a blow-up.

    ``rng`` draws the mocap noise and, with a lab on the plant, the run's conditions
    (``mean_conditions``: those at their means, without noise)."""
    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, got {duration}")
    if abs(mpc.dt - mocap.period) > 1e-6:
        raise ValueError(f"mpc.dt={mpc.dt:g} is invalid; allowed: the mocap period "
                         f"1/mocap.rate_hz={mocap.period:.6g} s (the MPC runs per frame)")
    sub = inner_periods(mocap, plant)
    start_pos = reference.sample(np.array([0.0])).pos[0]
    linked = getattr(plant, "lab", None) is not None
    if linked:
        plant.reset(start_pos, None if mean_conditions else rng)
    else:
        plant.reset(start_pos)
    mocap.reset(rng)
    for _ in range(mocap.latency_frames):  # pre-roll: frames of the hover before t = 0
        mocap.capture(0.0, plant.position, plant.quaternion)
    n = int(round(duration / mocap.period))
    horizon_t = mpc.dt * np.arange(mpc.horizon + 1)
    # every frame's horizon at once (pointwise maths: the numbers of one call per frame)
    times = np.array([k * mocap.period for k in range(n)])[:, None] + horizon_t[None, :]
    xrefs, arefs = translational_reference(reference, times.ravel())
    xrefs = xrefs.reshape(n, mpc.horizon + 1, -1)
    arefs = arefs.reshape(n, mpc.horizon + 1, -1)
    mpc.reset(np.concatenate([start_pos, np.zeros(3)]), xrefs[0])
    # the log, a row per frame: numbers in one block (columns NUMERIC), the rest per column
    block = np.empty((n, len(NUMERIC)))
    iterations, status = np.zeros(n, dtype=np.int64), np.empty(n, dtype=object)
    success, fallback = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    dense_t, dense_p = np.empty(n * sub + 1), np.empty((n * sub + 1, 3))
    dense_t[0], dense_p[0], m = 0.0, start_pos, 1
    # the plan interpolated over each frame's inner periods (weights j / sub), yaw 0
    weights = np.array([j / sub for j in range(sub)])
    setpoints = np.zeros((sub, len(SETPOINT_COLUMNS)))
    rows, wall0, diverged = 0, time.perf_counter(), False
    hover = np.tile(np.concatenate([start_pos, np.zeros(3)]), (mpc.horizon + 1, 1))
    packets = [Packet(-mocap.period, -np.inf, hover, np.zeros(3), start_pos, np.zeros(3), 0.0)]
    onboard = bool(getattr(plant, "onboard_estimate", False))
    for k in range(n):
        t = k * mocap.period
        true_pos, true_vel = plant.position, plant.velocity
        frame = mocap.capture(t, true_pos, plant.quaternion)
        x_est = np.concatenate([frame.pos, frame.vel])
        xref, aref = xrefs[k], arefs[k]
        step = mpc.step(x_est, xref, aref[:-1])  # inputs regularised to the path's acceleration
        block[k] = np.concatenate([[t], frame.pos, frame.quat, frame.vel, plant.body_rates,
                                   step.u, true_pos, true_vel, xref[0],
                                   [1e3 * step.solve_time]])
        iterations[k], status[k] = step.iterations, str(step.status)
        success[k], fallback[k], rows = bool(step.success), bool(step.fallback), k + 1
        plan = step.plan
        if linked:
            packets = _live(packets, t)
            packets.append(Packet(t, t + plant.radio_delay(), np.asarray(plan), step.u,
                                  frame.pos, frame.vel, frame.t_capture))
            setpoints = link_setpoints(packets, t + plant.sample_dt * np.arange(sub),
                                       mocap.period, onboard)
        else:
            nodes = (1.0 - weights)[:, None] * plan[0] + weights[:, None] * plan[1]
            setpoints[:, 0:3], setpoints[:, 3:6] = nodes[:, T_POS], nodes[:, T_VEL]
            setpoints[:, 6:9] = step.u
        ts, ps, blew_up = step_periods(plant, setpoints)
        dense_t[m: m + len(ts)], dense_p[m: m + len(ts)], m = ts, ps, m + len(ts)
        if blew_up:
            diverged = True
            break
        if progress is not None:
            progress(k + 1, n)
        if np.linalg.norm(plant.position - xref[1, T_POS]) > divergence_m:
            diverged = True
            break
    columns = {c: block[:rows, i] for i, c in enumerate(NUMERIC)}
    log = pd.DataFrame({**columns, "iterations": iterations[:rows], "status": status[:rows],
                        "success": success[:rows], "fallback": fallback[:rows]})
    t_dense = dense_t[:m]
    return CascadeFlight(log=log, t_dense=t_dense, pos_dense=dense_p[:m],
                         pos_ref_dense=reference.sample(t_dense).pos,
                         wall_time=time.perf_counter() - wall0, diverged=diverged)
