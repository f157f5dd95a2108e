"""Models built from first principles only: the nominal model, and the oracle (true plant)."""

from __future__ import annotations

from typing import Optional

from knode_bench.models.base import DynamicsModel
from knode_bench.physics.dynamics import nominal_xdot, plant_xdot
from knode_bench.physics.layout import QUATERNION_LAYOUT, TRANSLATIONAL_LAYOUT
from knode_bench.physics.quaternion import quat_xdot
from knode_bench.physics.translational import translational_xdot
from knode_bench.physics.ops import Array, Ops
from knode_bench.physics.params import DragParams, VehicleParams


class NominalModel(DynamicsModel):
    """Eq. 5: rigid-body dynamics with no aerodynamic drag (the paper's nominal MPC)."""
    reusable = True  # immutable: one object may serve many jobs (experiments.common.build_node)

    name = "nominal"

    def __init__(self, vehicle: VehicleParams) -> None:
        self.vehicle = vehicle

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return nominal_xdot(x, u, self.vehicle, ops)


class QuaternionNominalModel(DynamicsModel):
    """Rigid-body dynamics on the 13-D quaternion state (physics/quaternion.py): the physics
    part of models of real flights. ``hold_rates``: body rates held (no torque model)."""
    reusable = True

    name = "nominal_quat"
    layout = QUATERNION_LAYOUT

    def __init__(self, vehicle: VehicleParams, hold_rates: bool = False) -> None:
        self.vehicle, self.hold_rates = vehicle, bool(hold_rates)

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return quat_xdot(x, u, self.vehicle, ops, self.hold_rates)


class OracleModel(DynamicsModel):
    """The true simulated dynamics (nominal + drag): an upper bound for any learned model."""
    reusable = True  # immutable: one object may serve many jobs (experiments.common.build_node)

    name = "oracle"

    def __init__(self, vehicle: VehicleParams, drag: Optional[DragParams]) -> None:
        self.vehicle, self.drag = vehicle, drag

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return plant_xdot(x, u, self.vehicle, self.drag, ops)


class TranslationalModel(DynamicsModel):
    """The cascade's nominal model (Sec. IV-A): a double integrator in the acceleration command.

    State [position m, velocity m/s], input the world-frame acceleration command (m/s^2,
    gravity excluded) that the geometric controller realises.
    """
    reusable = True  # immutable: one object may serve many jobs (experiments.common.build_node)

    name = "nominal"
    layout = TRANSLATIONAL_LAYOUT

    def __init__(self, vehicle: Optional[VehicleParams] = None) -> None:
        self.vehicle = vehicle  # unused: kept so every model takes the vehicle alike

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return translational_xdot(x, u, ops)
