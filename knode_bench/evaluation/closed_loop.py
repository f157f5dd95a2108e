"""Closed-loop flight: MPC at its rate over the plant at its sampling interval (ZOH)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional, Protocol

import numpy as np

from knode_bench.control.mpc import MPC
from knode_bench.control.reference import reference_states
from knode_bench.physics import layout
from knode_bench.plants.sim import SimulatedPlant
from knode_bench.trajectories.base import Reference


@dataclass
class Flight:
    """One closed-loop flight.

    Control-step arrays (K = number of MPC updates): t (K,), x (K, 12) measured state,
    xref (K, 12), u (K, 4), solve_time (K,) s, iterations (K,), status (K,) str,
    success (K,) bool, fallback (K,) bool. Dense plant samples: t_dense (M,), x_dense (M, 12)
    and their reference positions pos_ref_dense (M, 3); rotors_dense (M, 4) rad/s the rotor
    speeds at those samples where the plant reports them (PlantSegment.rotors; the first
    row: the first segment's first). wall_time: s for the whole flight.
    """

    t: np.ndarray
    x: np.ndarray
    xref: np.ndarray
    u: np.ndarray
    solve_time: np.ndarray
    iterations: np.ndarray
    status: np.ndarray
    success: np.ndarray
    fallback: np.ndarray
    t_dense: np.ndarray
    x_dense: np.ndarray
    pos_ref_dense: np.ndarray
    wall_time: float
    diverged: bool = False
    rotors_dense: Optional[np.ndarray] = None  # (M, 4) rad/s, from a plant that reports them


class Adapter(Protocol):
    """Refines the MPC's model in flight (e.g. training.online.OnlineLearner)."""

    def observe(self, t0: float, x0: np.ndarray, u: np.ndarray, seg) -> None:
        """The plant went from x0 at t0 through seg (PlantSegment) with u held."""

    def parameters_at(self, t: float) -> Optional[np.ndarray]:
        """New residual numbers usable at t (MPC.set_residual_parameters), or None."""


def hover_state(reference: Reference) -> np.ndarray:
    """Hover at the reference's start point: the initial state of every flight."""
    x0 = np.zeros(layout.NX)
    x0[layout.POS] = reference.sample(np.array([0.0])).pos[0]
    return x0


def fly(plant: SimulatedPlant, mpc: MPC, reference: Reference, duration: float,
        x0: Optional[np.ndarray] = None,
        progress: Optional[Callable[[int, int], None]] = None,
        divergence_m: float = 10.0, adapter: Optional[Adapter] = None) -> Flight:
    """Fly ``reference`` for ``duration`` s; the MPC sees the exact state at each update.

    ``adapter``: sees every plant interval and may hand the MPC new residual numbers before
    any step (online learning, on the simulated clock).

    A flight whose position error exceeds ``divergence_m``, or whose plant integration
    fails, is stopped and marked diverged (recorded, never raised).
    """
    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, got {duration}")
    n_steps = int(round(duration / mpc.dt))
    g = mpc.vehicle.gravity
    x = hover_state(reference) if x0 is None else np.asarray(x0, dtype=float)
    horizon_t = mpc.dt * np.arange(mpc.horizon + 1)
    rec = {k: [] for k in ("t", "x", "xref", "u", "solve_time", "iterations", "status",
                           "success", "fallback")}
    dense_t, dense_x, dense_rotors = [np.array([0.0])], [x[None]], []
    start = time.perf_counter()
    # every horizon's reference at once (pointwise maths: the same numbers as one call per
    # step, at a fraction of the cost); row k is the horizon of the update at t = k dt
    times = np.array([k * mpc.dt for k in range(n_steps)])[:, None] + horizon_t[None, :]
    refs = reference_states(reference.sample(times.ravel()), g).reshape(
        n_steps, mpc.horizon + 1, -1)
    mpc.reset(x, refs[0])
    diverged = False
    rotors = None  # the rotor speeds, from a plant that reports them (PlantSegment.rotors)
    for k in range(n_steps):
        t = k * mpc.dt
        xref = refs[k]
        theta = adapter.parameters_at(t) if adapter is not None else None
        if theta is not None:
            mpc.set_residual_parameters(theta)
        try:
            step = mpc.step(x, xref, rotors=rotors)
        except RuntimeError:  # the solver failed on the state (e.g. the vehicle flipped)
            diverged = True
            break
        for key, val in (("t", t), ("x", x), ("xref", xref[0]), ("u", step.u),
                         ("solve_time", step.solve_time), ("iterations", step.iterations),
                         ("status", step.status), ("success", step.success),
                         ("fallback", step.fallback)):
            rec[key].append(val)
        try:
            seg = plant.advance(t, x, step.u, mpc.dt)
        except RuntimeError:  # the plant blew up (e.g. a non-finite input): record, stop
            diverged = True
            break
        if adapter is not None:
            adapter.observe(t, x, step.u, seg)
        dense_t.append(seg.t)
        dense_x.append(seg.x)
        if seg.rotors is not None:
            dense_rotors.append(seg.rotors)
        x = seg.x[-1]
        rotors = None if seg.rotors is None else seg.rotors[-1]
        if progress is not None:
            progress(k + 1, n_steps)
        if not np.all(np.isfinite(x)) or np.linalg.norm(x[layout.POS] - xref[1, layout.POS]) > divergence_m:
            diverged = True
            break
    t_dense = np.concatenate(dense_t)
    return Flight(
        t=np.array(rec["t"]), x=np.array(rec["x"]), xref=np.array(rec["xref"]),
        u=np.array(rec["u"]), solve_time=np.array(rec["solve_time"]),
        iterations=np.array(rec["iterations"]), status=np.array(rec["status"], dtype=object),
        success=np.array(rec["success"]), fallback=np.array(rec["fallback"]),
        t_dense=t_dense, x_dense=np.vstack(dense_x),
        pos_ref_dense=reference.sample(t_dense).pos,
        wall_time=time.perf_counter() - start, diverged=diverged,
        rotors_dense=(np.vstack([dense_rotors[0][:1], *dense_rotors])
                      if dense_rotors and len(dense_rotors) == len(dense_t) - 1 else None))
