"""Models built from first principles only: the nominal model, and the oracle (true plant)."""

from __future__ import annotations

from typing import Optional

from knode_bench.models.base import DynamicsModel
from knode_bench.physics.dynamics import nominal_xdot, plant_xdot
from knode_bench.physics.ops import Array, Ops
from knode_bench.physics.params import DragParams, VehicleParams


class NominalModel(DynamicsModel):
    """Eq. 5: rigid-body dynamics with no aerodynamic drag (the paper's nominal MPC)."""

    name = "nominal"

    def __init__(self, vehicle: VehicleParams) -> None:
        self.vehicle = vehicle

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return nominal_xdot(x, u, self.vehicle, ops)


class OracleModel(DynamicsModel):
    """The true simulated dynamics (nominal + drag): an upper bound for any learned model."""

    name = "oracle"

    def __init__(self, vehicle: VehicleParams, drag: Optional[DragParams]) -> None:
        self.vehicle, self.drag = vehicle, drag

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        return plant_xdot(x, u, self.vehicle, self.drag, ops)
