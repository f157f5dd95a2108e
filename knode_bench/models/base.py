"""The model interface the MPC, open-loop prediction and training all use.

A model is ``xdot = model.xdot(x, u)`` on numpy, torch or CasADi arguments (the backend
follows the argument type) plus ``model.casadi_function()``, a CasADi ``Function``
(x[nx], u[nu]) -> xdot[nx] that the MPC embeds; the MPC never asks which model it has.
``model.layout`` names the state and input components (the 12-D quadrotor of Sec. III-A by
default, or the 6-D translational model of the cascade).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Optional

import casadi as ca

from knode_bench.physics.layout import QUADROTOR_LAYOUT, Layout
from knode_bench.physics.ops import Array, Ops


class DynamicsModel(ABC):
    """Continuous-time model of the quadrotor, xdot = f_model(x, u)."""

    name: str = "model"
    layout: Layout = QUADROTOR_LAYOUT

    @abstractmethod
    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        """State derivative (..., nx) for x (..., nx) and u (..., nu) in any backend."""

    def casadi_function(self) -> ca.Function:
        """CasADi Function f(x[nx], u[nu]) -> xdot[nx], built from :meth:`xdot` on SX symbols."""
        x = ca.SX.sym("x", self.layout.nx)
        u = ca.SX.sym("u", self.layout.nu)
        return ca.Function(f"{self.name}_xdot", [x, u], [self.xdot(x, u)], ["x", "u"], ["xdot"])

    def casadi_split(self) -> tuple[ca.Function, Optional[ca.Function]]:
        """(physics part, learned residual or None), each (x[nx], u[nu]) -> xdot[nx].

        The MPC's real-time scheme may hold the residual's Jacobian over an RK4 step; the
        physics part is always differentiated exactly.
        """
        return self.casadi_function(), None

    def residual_kernel(self):
        """The learned residual as normalise -> compiled core -> scale
        (:class:`~knode_bench.models.residual.ResidualKernel`), or None (no learned part, or
        one without a C kernel): the MPC's fast path then uses :meth:`casadi_split`."""
        return None

    def parametric_residual(self):
        """The learned residual as CasADi code with its fitted numbers as a runtime input
        (:class:`~knode_bench.models.parametric.ParametricResidual`), or None: the compiled
        open-loop step then embeds the model's numbers as constants (the MPC always does)."""
        return None

    def describe(self) -> dict:
        """Metadata recorded with every run."""
        return {"model": self.name, "layout": self.layout.as_dict()}
