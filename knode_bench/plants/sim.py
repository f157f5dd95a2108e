"""Simulated true plant: nominal dynamics plus translational drag, integrated with RK45."""

from __future__ import annotations

from typing import ClassVar, Optional

import numpy as np
from scipy.integrate import solve_ivp

from knode_bench.config.checks import declare, enforce, positive
from knode_bench.physics.dynamics import plant_xdot
from knode_bench.physics.ops import MATH
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants.base import PlantSegment


@declare(sample_dt=positive("s"), rtol=positive("1"), atol=positive("state units"))
class SimulatedPlant:
    """The paper's simulated quadrotor (Sec. IV-A): RK45 with outputs every ``sample_dt``.

    Args:
        vehicle: rigid-body parameters.
        drag: drag of the true plant; None gives a drag-free plant (= the nominal model).
        sample_dt: sampling interval of the recorded states, s (paper: 2 ms).
        rtol, atol: RK45 tolerances.
    """

    interface: ClassVar[str] = "sampled"

    def __init__(self, vehicle: VehicleParams, drag: Optional[DragParams] = None,
                 sample_dt: float = 0.002, rtol: float = 1e-8, atol: float = 1e-10,
                 name: str = "sim") -> None:
        self.vehicle, self.drag, self.sample_dt = vehicle, drag, float(sample_dt)
        self.rtol, self.atol, self.name = rtol, atol, name
        enforce(self, "plant")

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """True state derivative (batched numpy), for diagnostics and data labels."""
        return plant_xdot(x, u, self.vehicle, self.drag)

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray, duration: float) -> PlantSegment:
        """Hold u over [t0, t0 + duration] and return the samples at sample_dt after t0."""
        n = max(1, int(round(duration / self.sample_dt)))
        t_eval = t0 + self.sample_dt * np.arange(1, n + 1)
        u = np.asarray(u, dtype=float)
        vehicle, drag = self.vehicle, self.drag

        def rhs(_t: float, x: np.ndarray) -> np.ndarray:
            return plant_xdot(x, u, vehicle, drag, MATH)

        sol = solve_ivp(rhs, (t0, t_eval[-1]), np.asarray(x0, dtype=float), method="RK45",
                        t_eval=t_eval, rtol=self.rtol, atol=self.atol)
        if not sol.success:
            raise RuntimeError(f"plant integration failed at t={t0:.3f}s: {sol.message}")
        return PlantSegment(t=sol.t, x=sol.y.T)

    def describe(self) -> dict:
        """The drag of the true plant and the integrator, for the records."""
        return {"drag": None if self.drag is None else vars(self.drag).copy(),
                "sample_dt": self.sample_dt, "rtol": self.rtol, "atol": self.atol}
