"""Open-loop predictors of recorded flights: the state h = 1...H samples ahead from the
recorded rotor speeds (the nano-drone benchmark's protocol, tasks.multistep).

A predictor maps start states (S, 13) and the rotor speeds applied after them (S, H, 4)
[rad/s] to the predicted states (S, H, 13) on the quaternion state of
:mod:`knode_bench.physics.quaternion` (position m, velocity m/s, unit quaternion scalar
last, body rates rad/s). They are prediction-only: a closed-loop task refuses them
(``tasks``).
"""

from __future__ import annotations

from typing import ClassVar, Sequence

import numpy as np

from knode_bench.integrators import rk4_step
from knode_bench.models.base import DynamicsModel
from knode_bench.physics.layout import QUATERNION_LAYOUT
from knode_bench.physics.params import VehicleParams
from knode_bench.physics.quaternion import normalised, quat_xdot, rotor_wrench


def rollout(f, x0: np.ndarray, omega: np.ndarray, dt: float, vehicle: VehicleParams,
            substeps: int = 1) -> np.ndarray:
    """(S, H, 13) states after each of the H samples of omega (S, H, 4) [rad/s]: RK4 of
    ``f(x, u)`` on the quaternion state from x0 (S, 13), each sample's rotor speeds through
    the vehicle's mixer held over it, ``substeps`` steps a sample, the quaternion
    renormalised after each."""
    x = np.asarray(x0, float)
    u = rotor_wrench(np.asarray(omega, float), vehicle)  # (S, H, 4) [N, N*m]
    h = dt / substeps
    out = np.empty((x.shape[0], u.shape[1], x.shape[1]))
    for k in range(u.shape[1]):
        for _ in range(substeps):
            x = normalised(rk4_step(f, x, u[:, k], h))
        out[:, k] = x
    return out


class HoldPredictor:
    """The naive row: every state held at its start value."""

    reusable = True
    tasks: ClassVar[Sequence[str]] = ("multistep",)  # prediction only

    def __init__(self, name: str = "hold") -> None:
        self.name = name

    def predict(self, x0: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
        """(S, H, 13): x0 (S, 13) repeated over the H steps of omega (S, H, 4)."""
        return np.repeat(np.asarray(x0, float)[:, None, :], omega.shape[1], axis=1)


class RigidBodyPredictor:
    """The physics rows: rigid-body dynamics driven through the vehicle's mixer, RK4 at the
    samples' interval dt with each sample's rotor speeds held over it.

    Args:
        vehicle: mass, inertia, thrust and torque coefficients, rotor layout.
        hold_rates: body rates held at their start value (attitude integrated from them)
            instead of driven by the mixer's torques.
        substeps: RK4 steps per sample.
    """

    reusable = True
    tasks: ClassVar[Sequence[str]] = ("multistep",)

    def __init__(self, vehicle: VehicleParams, hold_rates: bool = False, substeps: int = 1,
                 name: str = "physics") -> None:
        self.vehicle, self.hold_rates, self.substeps, self.name = \
            vehicle, bool(hold_rates), int(substeps), name

    def predict(self, x0: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
        """(S, H, 13) states after each of the H samples of omega (S, H, 4) [rad/s]."""
        f = lambda s, v: quat_xdot(s, v, self.vehicle, hold_rates=self.hold_rates)  # noqa: E731
        return rollout(f, x0, omega, dt, self.vehicle, self.substeps)


class DynamicsPredictor:
    """Any model on the quaternion layout (a KNODE trained on real flights: physics part
    QuaternionNominalModel) as a predictor: RK4 of its xdot at the samples' interval, the
    rotor speeds through its vehicle's mixer, the quaternion renormalised each step."""

    def __init__(self, model: DynamicsModel, vehicle: VehicleParams) -> None:
        if model.layout != QUATERNION_LAYOUT:
            raise ValueError(f"model={model.name} is invalid for tasks.multistep; allowed: a "
                             "model on the quaternion layout (hold, physics*, a KNODE on "
                             "data=nanodrone)")
        self.model, self.vehicle, self.name = model, vehicle, model.name

    def predict(self, x0: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
        """(S, H, 13) states after each of the H samples of omega (S, H, 4) [rad/s]."""
        return rollout(self.model.xdot, x0, omega, dt, self.vehicle)
