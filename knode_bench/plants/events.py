"""A change of the true plant during a flight (#16: conditions to adapt to online).

An :class:`EventPlant` is the task's simulated plant before ``event.time`` and another
simulated plant after it; the event says what changes. Every event is one small class with
``time`` (s of flight) and :meth:`after`, and one ``conf/event/<name>.yaml``;
``python -m tasks.closed_loop event=<name>`` picks it. Only the flight sees the event: the
models' training data are flown on the plant without it, and the controllers are not told.

* :class:`Payload`: a payload of ``mass`` kg is picked up (hooked at the centre of mass:
  the mass grows, the inertia is kept).
* :class:`MotorLoss`: one motor gives ``efficiency`` times its commanded thrust (a chipped
  propeller, a weak motor): its gain in the plant's rotational mismatch
  (physics.params.RotationalMismatch.motor_gains, u_true = A diag(g) A^-1 u) drops, so the
  vehicle also gets a roll/pitch/yaw moment it did not ask for.
* :class:`Wind`: a steady wind of ``velocity`` m/s (world frame) starts: the drag acts on
  the velocity relative to the air (physics.dynamics.drag_acceleration).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar, Optional, Sequence

import numpy as np

from knode_bench.config.checks import (declare, enforce, in_range, list_of, number, one_of,
                                       positive)
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.plants.base import PlantSegment
from knode_bench.plants.sim import SimulatedPlant

EVENT_TIME = positive("s")
# what an event makes of the plant: (vehicle, drag, rotational mismatch)
After = tuple[VehicleParams, Optional[DragParams], Optional[RotationalMismatch]]


@declare(time=EVENT_TIME, mass=positive("kg"))
@dataclass(frozen=True)
class Payload:
    """A payload of ``mass`` kg picked up at ``time`` s (at the centre of mass)."""

    name: ClassVar[str] = "payload"
    time: float = 8.0  # s
    mass: float = 0.006  # kg (20 % of a 30 g Crazyflie; its payload limit is ~15 g)

    def __post_init__(self) -> None:
        enforce(self, "event")

    def after(self, vehicle: VehicleParams, drag: Optional[DragParams],
              mismatch: Optional[RotationalMismatch]) -> After:
        """(vehicle, drag, rotational mismatch) of the plant after the event."""
        return dataclasses.replace(vehicle, mass=vehicle.mass + self.mass), drag, mismatch


@declare(time=EVENT_TIME, motor=one_of(0, 1, 2, 3), efficiency=in_range(0, 1, "1", lo_open=True))
@dataclass(frozen=True)
class MotorLoss:
    """Motor ``motor`` (0-3, the columns of Eq. 3's mixing) gives ``efficiency`` of its
    commanded thrust from ``time`` s on."""

    name: ClassVar[str] = "motor_loss"
    time: float = 8.0  # s
    motor: int = 0
    efficiency: float = 0.95  # 1 (thrust out / thrust commanded)

    def __post_init__(self) -> None:
        enforce(self, "event")

    def after(self, vehicle: VehicleParams, drag: Optional[DragParams],
              mismatch: Optional[RotationalMismatch]) -> After:
        base = mismatch if mismatch is not None else RotationalMismatch()
        gains = list(base.motor_gains)
        gains[self.motor] *= self.efficiency
        return vehicle, drag, dataclasses.replace(base, motor_gains=tuple(gains))


@declare(time=EVENT_TIME, velocity=list_of(number("m/s"), length=3))
@dataclass(frozen=True)
class Wind:
    """A steady wind of ``velocity`` (3,) m/s, world frame, from ``time`` s on."""

    name: ClassVar[str] = "wind"
    time: float = 8.0  # s
    velocity: Sequence[float] = (1.0, 0.0, 0.0)  # m/s (a light breeze, Beaufort 1)

    def __post_init__(self) -> None:
        enforce(self, "event")
        object.__setattr__(self, "velocity", tuple(float(v) for v in self.velocity))

    def after(self, vehicle: VehicleParams, drag: Optional[DragParams],
              mismatch: Optional[RotationalMismatch]) -> After:
        base = drag if drag is not None else DragParams()
        return vehicle, dataclasses.replace(base, wind=self.velocity), mismatch


class EventPlant:
    """``plant`` (a simulated plant) until ``event.time``, then the plant the event makes of
    it. ``event.time`` must fall on a control step (a segment never spans it). Stateless:
    :meth:`advance` picks the phase by its start time."""

    interface: ClassVar[str] = "sampled"

    def __init__(self, plant: SimulatedPlant, event) -> None:
        if not isinstance(plant, SimulatedPlant):
            raise ValueError(f"event={event.name} is invalid with plant={plant.name}; allowed: "
                             "a simulated plant (plant=sim_drag, sim_nodrag)")
        self.before, self.event = plant, event
        vehicle, drag, mismatch = event.after(plant.vehicle, plant.drag, plant.mismatch)
        self.after = SimulatedPlant(vehicle, drag, plant.sample_dt, plant.rtol, plant.atol,
                                    plant.integrator, plant.name, mismatch)
        self.name, self.sample_dt = plant.name, plant.sample_dt

    @property
    def event_time(self) -> float:
        """s: when the plant changes."""
        return float(self.event.time)

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray, duration: float) -> PlantSegment:
        """As SimulatedPlant.advance; a segment starting at or after the event time flies
        the changed plant."""
        if t0 + 1e-9 < self.event_time:
            if t0 + duration > self.event_time + 1e-9:
                raise ValueError(f"event.time={self.event_time:g} is invalid; allowed: a "
                                 f"multiple of the control period ({duration:g} s)")
            return self.before.advance(t0, x0, u, duration)
        return self.after.advance(t0, x0, u, duration)

    def describe(self) -> dict:
        """The plant before the event, the event and its sizes, for the records."""
        return {**self.before.describe(), "event": self.event.name,
                **{f"event_{k}": v for k, v in vars(self.event).items()}}
