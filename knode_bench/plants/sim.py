"""Simulated true plant: nominal dynamics plus translational drag, integrated with RK45.

``integrator="compiled"`` (default) runs scipy's RK45 algorithm as generated C on the
CasADi form of the same physics (:mod:`knode_bench.integrators.rk45`): one call per
segment instead of one Python call per right-hand side, equal to ``solve_ivp`` to rounding
(tested on full flights). ``integrator="scipy"`` calls ``solve_ivp`` itself (the reference;
also used when no C compiler is available).
"""

from __future__ import annotations

import functools
import hashlib
from typing import ClassVar, Optional

import casadi as ca
import numpy as np

from knode_bench.config.checks import declare, enforce, one_of, positive
from knode_bench.integrators import rk45
from knode_bench.physics import layout
from knode_bench.physics.dynamics import plant_xdot
from knode_bench.physics.ops import MATH
from knode_bench.physics.params import DragParams, RotationalMismatch, VehicleParams
from knode_bench.plants.base import PlantSegment


INTEGRATORS = ("compiled", "scipy")


@functools.lru_cache(maxsize=16)
def compiled_integrator(vehicle: VehicleParams, drag: Optional[DragParams],
                        mismatch: Optional[RotationalMismatch] = None
                        ) -> Optional[rk45.CompiledRK45]:
    """The compiled RK45 of plant_xdot for this vehicle, drag and rotational mismatch (None
    without a compiler); built once per process and once per machine (code cache)."""
    key = (vehicle, drag) if mismatch is None or mismatch.identity else (vehicle, drag, mismatch)
    tag = hashlib.sha256(repr(key).encode()).hexdigest()[:10]
    x, u = ca.SX.sym("x", layout.NX), ca.SX.sym("u", layout.NU)
    rhs = ca.Function(f"plant_xdot_{tag}", [x, u],
                      [plant_xdot(x, u, vehicle, drag, mismatch=mismatch)])
    return rk45.load(rhs)


@declare(sample_dt=positive("s"), rtol=positive("1"), atol=positive("state units"),
         integrator=one_of(*INTEGRATORS))
class SimulatedPlant:
    """The paper's simulated quadrotor (Sec. IV-A): RK45 with outputs every ``sample_dt``.

    Args:
        vehicle: rigid-body parameters.
        drag: drag of the true plant; None gives a drag-free plant (= the nominal model).
        sample_dt: sampling interval of the recorded states, s (paper: 2 ms).
        rtol, atol: RK45 tolerances.
        integrator: "compiled" (scipy's RK45 as generated C; default) or "scipy"
            (``solve_ivp`` with a Python right-hand side; the reference).
        mismatch: the true vehicle's rotational differences from ``vehicle`` (#16:
            inertia, centre of mass, motor gains); None: none.
    """

    interface: ClassVar[str] = "sampled"
    reusable = True  # stateless (advance is a pure function): one object may serve many jobs

    def __init__(self, vehicle: VehicleParams, drag: Optional[DragParams] = None,
                 sample_dt: float = 0.002, rtol: float = 1e-8, atol: float = 1e-10,
                 integrator: str = "compiled", name: str = "sim",
                 mismatch: Optional[RotationalMismatch] = None) -> None:
        self.vehicle, self.drag, self.sample_dt = vehicle, drag, float(sample_dt)
        self.mismatch = mismatch
        self.rtol, self.atol, self.name = rtol, atol, name
        self.integrator = integrator
        enforce(self, "plant")

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """True state derivative (batched numpy), for diagnostics and data labels."""
        return plant_xdot(x, u, self.vehicle, self.drag, mismatch=self.mismatch)

    def advance(self, t0: float, x0: np.ndarray, u: np.ndarray, duration: float) -> PlantSegment:
        """Hold u over [t0, t0 + duration] and return the samples at sample_dt after t0."""
        n = max(1, int(round(duration / self.sample_dt)))
        t_eval = t0 + self.sample_dt * np.arange(1, n + 1)
        u = np.asarray(u, dtype=float)
        vehicle, drag, mismatch = self.vehicle, self.drag, self.mismatch
        fast = (compiled_integrator(vehicle, drag, mismatch) if self.integrator == "compiled"
                else None)
        if fast is not None:
            x = fast.solve(t0, np.asarray(x0, dtype=float), u, t_eval, self.rtol, self.atol)
            return PlantSegment(t=t_eval, x=x)

        def rhs(_t: float, x: np.ndarray) -> np.ndarray:
            return plant_xdot(x, u, vehicle, drag, MATH, mismatch=mismatch)

        from scipy.integrate import solve_ivp  # the reference path only (~1 s to import)

        sol = solve_ivp(rhs, (t0, t_eval[-1]), np.asarray(x0, dtype=float), method="RK45",
                        t_eval=t_eval, rtol=self.rtol, atol=self.atol)
        if not sol.success:
            raise RuntimeError(f"plant integration failed at t={t0:.3f}s: {sol.message}")
        return PlantSegment(t=sol.t, x=sol.y.T)

    def describe(self) -> dict:
        """The drag of the true plant and the integrator, for the records."""
        return {"drag": None if self.drag is None else vars(self.drag).copy(),
                "mismatch": None if self.mismatch is None else vars(self.mismatch).copy(),
                "sample_dt": self.sample_dt, "rtol": self.rtol, "atol": self.atol,
                "integrator": self.integrator}
