"""Array "ops" namespaces: the only place where the numerical backend is chosen.

The physics is written once against the small interface below and evaluated with numpy
(plant, batched over leading axes), CasADi SX/MX (MPC; column vectors) or torch (training,
batched over leading axes). Every function takes and returns *components*: a state of
shape (..., 12) is split into scalar-like component arrays of shape (...) with
:meth:`Ops.split` and reassembled with :meth:`Ops.stack`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import functools
import math

import casadi as ca
import numpy as np

Array = Any  # np.ndarray | torch.Tensor | casadi.SX | casadi.MX


@dataclass(frozen=True)
class Ops:
    """Elementwise maths plus split/stack for one backend.

    Attributes:
        name: backend name ("numpy", "torch" or "casadi").
        sin, cos, tan, abs, sqrt: elementwise functions.
        split: ``split(x, n)`` -> list of n components along the last axis (rows for CasADi).
        stack: ``stack(components)`` -> array with the components along the last axis.
    """

    name: str
    sin: Callable[[Array], Array]
    cos: Callable[[Array], Array]
    tan: Callable[[Array], Array]
    abs: Callable[[Array], Array]
    sqrt: Callable[[Array], Array]
    split: Callable[[Array, int], list]
    stack: Callable[[Sequence[Array]], Array]


def _np_split(x: Array, n: int) -> list:
    x = np.asarray(x, dtype=float)
    if x.shape[-1] != n:
        raise ValueError(f"expected last axis of length {n}, got shape {x.shape}")
    return [x[..., i] for i in range(n)]


def _np_stack(parts: Sequence[Array]) -> Array:
    return np.stack(np.broadcast_arrays(*parts), axis=-1)


NUMPY = Ops("numpy", np.sin, np.cos, np.tan, np.abs, np.sqrt, _np_split, _np_stack)


def _ca_split(x: Array, n: int) -> list:
    if x.shape[0] != n:
        raise ValueError(f"expected a column of {n} rows, got shape {x.shape}")
    return [x[i] for i in range(n)]


CASADI = Ops("casadi", ca.sin, ca.cos, ca.tan, ca.fabs, ca.sqrt, _ca_split,
             lambda parts: ca.vertcat(*parts))


@functools.lru_cache(maxsize=1)
def torch_ops() -> Ops:
    """The torch namespace (imported lazily: torch is heavy and only training needs it)."""
    import torch

    def split(x: Array, n: int) -> list:
        if x.shape[-1] != n:
            raise ValueError(f"expected last axis of length {n}, got shape {tuple(x.shape)}")
        return list(torch.unbind(x, dim=-1))

    def stack(parts: Sequence[Array]) -> Array:
        parts = [p if isinstance(p, torch.Tensor) else torch.as_tensor(p) for p in parts]
        return torch.stack(torch.broadcast_tensors(*parts), dim=-1)

    return Ops("torch", torch.sin, torch.cos, torch.tan, torch.abs, torch.sqrt, split, stack)


def ops_for(x: Array) -> Ops:
    """Pick the namespace that matches an array's type."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return CASADI
    if type(x).__module__.startswith("torch"):
        return torch_ops()
    return NUMPY


def _math_split(x: Array, n: int) -> list:
    parts = [float(v) for v in x]
    if len(parts) != n:
        raise ValueError(f"expected {n} components, got {len(parts)}")
    return parts


def _math_stack(parts: Sequence[Array]) -> Array:
    return np.array(parts, dtype=float)


# Scalar fast path for one state at a time (the ODE right-hand side of the plant): the same
# physics, evaluated on Python floats, ~10x faster than numpy's per-call overhead.
MATH = Ops("math", math.sin, math.cos, math.tan, abs, math.sqrt, _math_split, _math_stack)
