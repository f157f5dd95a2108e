"""A learned residual as CasADi code whose fitted numbers are a runtime input.

A model whose residual is written against :meth:`ResidualModel.numbers` (the GP: its
training inputs, weights, length scales, normalisation) evaluates the same expressions
(``ResidualModel.residual``) on CasADi symbols in place of those numbers. The generated
code then depends on the model's structure only (which inputs and outputs, how many
points, the physics it corrects), so every model of one structure, e.g. the GPs of every
seed and every training setup of a study, shares one compiled open-loop batch step
(evaluation/rollout.py) and passes its numbers as ``theta``. The values equal those with
the numbers compiled in as constants to rounding, not to the last bit: with constants,
CasADi folds products of two of them (c1 * (c2 * z) -> (c1 * c2) * z), which rounds
differently (tests/models/test_parametric.py).

The MPC's Riccati step keeps the numbers compiled in. Measured with them at run time
(the same 20 s GP-MPC flight, twice each on one machine): 0.79 and 0.83 ms median solve
against 0.57 and 0.60 ms, because the folded products are then computed at every step;
and the physical analog's GP-MPC flights moved by up to 12 % (the cascade amplifies
rounding-level differences).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Optional

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class ParametricResidual:
    """``fn(x[nx], u[nu], theta) -> r[nx]``: the residual on every state-derivative row
    (structural zeros where it adds nothing); ``theta`` (n,) this model's numbers; ``name``
    a C identifier of the structure (the same for every model whose code is the same)."""

    fn: ca.Function
    theta: np.ndarray
    name: str


def _symbols(numbers: dict, theta: ca.SX) -> dict:
    """theta split into the shapes of ``numbers``: 0-d -> 1x1, (k,) -> (k, 1) columns,
    (n, k) -> (n, k) matrices (column-major, as :func:`pack` lays them out)."""
    out, at = {}, 0
    for key, value in numbers.items():
        shape = np.shape(value)
        size = int(np.prod(shape))
        part = theta[at:at + size]
        out[key] = ca.reshape(part, *shape) if len(shape) == 2 else part
        at += size
    return out


def pack(numbers: dict) -> np.ndarray:
    """theta (n,): every number of ``numbers`` in order, matrices column-major (CasADi's)."""
    return np.concatenate([np.ravel(np.asarray(v, dtype=float), order="F")
                           for v in numbers.values()])


def parametric_residual(model) -> Optional[ParametricResidual]:
    """The :class:`ParametricResidual` of a residual model, or None when it has no
    ``numbers()`` (its residual reads its own attributes)."""
    numbers = model.numbers()
    if numbers is None:
        return None
    lay = model.layout
    theta_values = pack(numbers)
    x, u = ca.SX.sym("x", lay.nx), ca.SX.sym("u", lay.nu)
    theta = ca.SX.sym("theta", theta_values.size)
    rows = [ca.SX(1, 1)] * lay.nx
    out_idx = [lay.state.index(n) for n in model.spec.outputs]
    for j, r in zip(out_idx, model.residual(x, u, numbers=_symbols(numbers, theta))):
        rows[j] = r
    fn = ca.Function("residual_p", [x, u, theta], [ca.vertcat(*rows)])
    digest = hashlib.sha256(fn.serialize().encode()).hexdigest()[:10]
    return ParametricResidual(fn, theta_values, f"{type(model).__name__.lower()}_p_{digest}")
