"""Array "ops" namespaces: the only place where the numerical backend is chosen.

The physics and the learned models are written once against the small interface below and
evaluated with numpy (plant, batched over leading axes), plain floats (the plant's ODE
right-hand side), CasADi SX/MX (MPC; column vectors) or torch (training, batched).

Two kinds of values travel through it:
  * components: a state of shape (..., 12) is split into 12 arrays of shape (...) with
    :meth:`Ops.split` and reassembled with :meth:`Ops.stack`;
  * feature vectors (..., k) (CasADi: (k, 1) columns) for the networks and kernels, used
    with :meth:`Ops.linear` (h @ W.T + b) and :meth:`Ops.sumsq` (sum of squares over k).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import casadi as ca
import numpy as np

Array = Any  # np.ndarray | torch.Tensor | casadi.SX | casadi.MX | float


@dataclass(frozen=True)
class Ops:
    """Elementwise maths, split/stack and two vector operations for one backend.

    Attributes:
        name: backend name ("numpy", "math", "torch" or "casadi").
        sin, cos, tan, abs, sqrt, exp, tanh: elementwise functions.
        split: ``split(x, n)`` -> list of n components along the last axis (rows for CasADi).
        stack: ``stack(components)`` -> array with the components along the last axis.
        linear: ``linear(h, W, b)`` -> h @ W.T + b for h (..., k), W (m, k), b (m,); torch
            also takes an ensemble, h (E, B, k), W (E, m, k), b (E, 1, m), member by member.
        sumsq: ``sumsq(h)`` -> sum of squares over the feature axis, keeping it (..., 1).
        const: ``const(c, like)`` -> the numpy constant c (k,) as a value of ``like``'s
            backend, to combine elementwise with a feature vector (torch: a tensor of like's
            dtype and device, so that autograd sees it; CasADi: a (k, 1) DM column, or
            c itself when it is a CasADi symbol, as ``linear``'s W and b may be).
    """

    name: str
    sin: Callable[[Array], Array]
    cos: Callable[[Array], Array]
    tan: Callable[[Array], Array]
    abs: Callable[[Array], Array]
    sqrt: Callable[[Array], Array]
    exp: Callable[[Array], Array]
    tanh: Callable[[Array], Array]
    split: Callable[[Array, int], list]
    stack: Callable[[Sequence[Array]], Array]
    linear: Callable[[Array, np.ndarray, np.ndarray], Array]
    sumsq: Callable[[Array], Array]
    const: Callable[[np.ndarray, Array], Array]


def _np_split(x: Array, n: int) -> list:
    x = np.asarray(x, dtype=float)
    if x.shape[-1] != n:
        raise ValueError(f"expected last axis of length {n}, got shape {x.shape}")
    return [x[..., i] for i in range(n)]


def _np_stack(parts: Sequence[Array]) -> Array:
    return np.stack(np.broadcast_arrays(*parts), axis=-1)


NUMPY = Ops("numpy", np.sin, np.cos, np.tan, np.abs, np.sqrt, np.exp, np.tanh,
            _np_split, _np_stack,
            lambda h, W, b: np.asarray(h) @ np.asarray(W).T + np.asarray(b),
            lambda h: np.sum(np.asarray(h) ** 2, axis=-1, keepdims=True),
            lambda c, like: np.asarray(c, dtype=float))


def _math_split(x: Array, n: int) -> list:
    parts = [float(v) for v in x]
    if len(parts) != n:
        raise ValueError(f"expected {n} components, got {len(parts)}")
    return parts


# Scalar fast path for one state at a time (the ODE right-hand side of the plant): the same
# physics on Python floats, ~5x faster than numpy's per-call overhead; vectors are numpy.
MATH = Ops("math", math.sin, math.cos, math.tan, abs, math.sqrt, math.exp, math.tanh,
           _math_split, lambda parts: np.array(parts, dtype=float), NUMPY.linear, NUMPY.sumsq,
           NUMPY.const)


def _ca_split(x: Array, n: int) -> list:
    if x.shape[0] != n:
        raise ValueError(f"expected a column of {n} rows, got shape {x.shape}")
    return [x[i] for i in range(n)]


def _ca_value(c: Array) -> Array:
    """A numpy constant as a DM; a CasADi symbol (a model's numbers as a runtime input,
    see models.parametric) as it is."""
    return c if isinstance(c, (ca.SX, ca.MX)) else ca.DM(np.asarray(c, dtype=float))


CASADI = Ops("casadi", ca.sin, ca.cos, ca.tan, ca.fabs, ca.sqrt, ca.exp, ca.tanh,
             _ca_split, lambda parts: ca.vertcat(*parts),
             lambda h, W, b: ca.mtimes(_ca_value(W), h) + _ca_value(b),
             lambda h: ca.sumsqr(h),
             lambda c, like: _ca_value(c))


@functools.lru_cache(maxsize=1)
def torch_ops() -> Ops:
    """The torch namespace (imported lazily: torch is heavy and only training needs it)."""
    import torch

    def split(x: Array, n: int) -> list:
        if x.shape[-1] != n:
            raise ValueError(f"expected last axis of length {n}, got shape {tuple(x.shape)}")
        return list(torch.unbind(x, dim=-1))

    def stack(parts: Sequence[Array]) -> Array:
        ref = next((p for p in parts if isinstance(p, torch.Tensor)), None)
        parts = [p if isinstance(p, torch.Tensor) else
                 torch.as_tensor(p, dtype=ref.dtype if ref is not None else None) for p in parts]
        return torch.stack(torch.broadcast_tensors(*parts), dim=-1)

    def linear(h: Array, W: Any, b: Any) -> Array:
        W = W if isinstance(W, torch.Tensor) else torch.as_tensor(W, dtype=h.dtype)
        b = b if isinstance(b, torch.Tensor) else torch.as_tensor(b, dtype=h.dtype)
        if W.dim() == 3:  # (E, m, k): an ensemble, each member's product on its own
            return torch.stack([h[e] @ W[e].T for e in range(W.shape[0])]) + b
        return h @ W.T + b

    return Ops("torch", torch.sin, torch.cos, torch.tan, torch.abs, torch.sqrt, torch.exp,
               torch.tanh, split, stack, linear,
               lambda h: torch.sum(h**2, dim=-1, keepdim=True),
               lambda c, like: torch.as_tensor(c, dtype=like.dtype, device=like.device))


def ops_for(x: Array) -> Ops:
    """Pick the namespace that matches an array's type."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return CASADI
    if type(x).__module__.startswith("torch"):
        return torch_ops()
    return NUMPY
