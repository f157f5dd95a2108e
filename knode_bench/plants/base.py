"""The plant protocols: what a true plant must offer for a task to fly it.

Three interfaces, each a written protocol; a plant class says which one it implements in its
``interface`` class attribute, so a task can refuse a plant before any work (preflight reads
the attribute of the ``_target_`` class without building the plant):

* ``sampled`` (:class:`SampledPlant`): the 12-D quadrotor advanced with motor commands held
  over an interval, states sampled every ``sample_dt`` (tasks.closed_loop, tasks.open_loop,
  the simulated training data).
* ``setpoint`` (:class:`SetpointPlant`): a vehicle with its own on-board controller that
  tracks position/velocity/acceleration set-points (tasks.cascade, tasks.cascade_open_loop,
  the cascade's training data).
* ``logs`` (:class:`FlightLogPlant`): recorded flights only; nothing can be flown
  (the cascade's training data and tasks.cascade_open_loop).
* ``rotor_logs`` (:class:`FlightLogPlant` of v2 logs): recorded flights with their rotor
  speeds (real flights: tasks.multistep).

A new plant is one class implementing one of these plus one ``conf/plant/<name>.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Optional, Protocol, Sequence

import numpy as np
import pandas as pd

INTERFACES: dict[str, str] = {
    "sampled": "advanced with motor commands (SampledPlant)",
    "setpoint": "flown through an on-board set-point controller (SetpointPlant)",
    "logs": "recorded flight logs (FlightLogPlant)",
    "rotor_logs": "recorded flights with rotor speeds, flight logs v2 (FlightLogPlant)",
}


@dataclass(frozen=True)
class PlantSegment:
    """Plant samples over one zero-order-hold interval: t (K,), x (K, 12), excluding the start;
    ``rotors`` (K, 4) rad/s: the rotor speeds, from a plant that has them (else None)."""

    t: np.ndarray
    x: np.ndarray
    rotors: Optional[np.ndarray] = None


@dataclass(frozen=True)
class SetPoint:
    """What the base station sends on board: world-frame pos (m), vel (m/s), acc (m/s^2)."""

    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    yaw: float = 0.0  # rad


class SampledPlant(Protocol):
    """A plant advanced with a held input u (4,) [thrust N, moments N*m]."""

    interface: ClassVar[str]  # = "sampled"
    name: str
    sample_dt: float  # s, interval of the returned samples

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray,
                duration: float) -> PlantSegment:
        """Hold u over [t0, t0 + duration]; samples (K,), (K, 12) after t0."""

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """True state derivative (..., 12), for data labels and diagnostics."""

    def describe(self) -> dict: ...


class SetpointPlant(Protocol):
    """A vehicle stepped one inner-loop period at a time towards a set-point."""

    interface: ClassVar[str]  # = "setpoint"
    name: str
    sample_dt: float  # s, one inner-loop period
    t: float  # s, time since reset

    def reset(self, pos: np.ndarray) -> None:
        """Hover at pos (m), at rest; t = 0."""

    def step(self, setpoint: SetPoint) -> None:
        """One inner-loop period; raises RuntimeError when the state blows up.
        (Optional: ``step_periods(setpoints)`` for several at once, see below.)"""

    @property
    def position(self) -> np.ndarray: ...  # (3,) m

    @property
    def velocity(self) -> np.ndarray: ...  # (3,) m/s

    @property
    def quaternion(self) -> np.ndarray: ...  # (4,) [qx, qy, qz, qw]

    @property
    def body_rates(self) -> np.ndarray: ...  # (3,) rad/s

    def describe(self) -> dict: ...


SETPOINT_COLUMNS = ("x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "yaw")  # rows of step_periods
# a plant whose on-board controller acts on an estimate (``onboard_estimate``) takes it in
# the next columns of step_periods: position m, velocity m/s
ESTIMATE_COLUMNS = ("est_x", "est_y", "est_z", "est_vx", "est_vy", "est_vz")
ESTIMATE = slice(len(SETPOINT_COLUMNS), len(SETPOINT_COLUMNS) + len(ESTIMATE_COLUMNS))
SETPOINT_POS = slice(SETPOINT_COLUMNS.index("x"), SETPOINT_COLUMNS.index("z") + 1)  # m
SETPOINT_ACC = slice(SETPOINT_COLUMNS.index("ax"), SETPOINT_COLUMNS.index("az") + 1)  # m/s^2
ESTIMATE_POS = slice(ESTIMATE.start, ESTIMATE.start + 3)  # the estimate's position, m


def step_periods(plant: SetpointPlant, setpoints: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, bool]:
    """Step ``plant`` one inner period per row of ``setpoints`` (k, 10): [pos m, vel m/s,
    acc m/s^2, yaw rad] (SETPOINT_COLUMNS). Returns the times (j,) s and positions (j, 3) m
    after each completed period, and whether the state blew up (then j < k; the plant stays
    at its last finite state). A plant may offer its own ``step_periods`` (the same numbers
    in one call); otherwise this calls ``plant.step`` per row."""
    own = getattr(plant, "step_periods", None)
    if own is not None:
        return own(setpoints)
    return step_each(plant, setpoints)


def step_each(plant: SetpointPlant, setpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """:func:`step_periods` by ``plant.step``, one row at a time."""
    times, positions, blew_up = [], [], False
    try:
        for sp in np.asarray(setpoints, dtype=float):
            plant.step(SetPoint(pos=sp[0:3], vel=sp[3:6], acc=sp[6:9], yaw=float(sp[9])))
            times.append(plant.t)
            positions.append(plant.position)
    except RuntimeError:
        blew_up = True
    return np.array(times, dtype=float), np.array(positions, dtype=float).reshape(-1, 3), blew_up


class FlightLogPlant(Protocol):
    """Recorded flights, each (split, meta {traj_id, radius, speed}, log frame)."""

    interface: ClassVar[str]  # = "logs"
    name: str

    def logs(self) -> Sequence[tuple[str, dict, pd.DataFrame]]:
        """The train and val logs, for a training dataset."""

    def test_logs(self) -> Sequence[tuple[str, dict, pd.DataFrame]]:
        """The logs to predict open loop."""

    def describe(self) -> dict: ...


def interface_of(plant_or_class) -> str:
    """The interface a plant (or plant class) declares; '' when it declares none."""
    return str(getattr(plant_or_class, "interface", ""))
