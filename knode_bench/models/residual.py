"""Hybrid models xdot = f(x, u) + Delta(x, u): the residual written once for every backend.

The residual sees a chosen set of state/input components (``inputs``, by name), normalised
as z = (feature - offset) / scale, and adds to a chosen set of state-derivative components
(``outputs``, by name), de-normalised by ``out_scale``. Subclasses define the map
z -> normalised residual: an MLP (KNODE) or a GP posterior mean written as a kernel sum.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from knode_bench.models.base import DynamicsModel
from knode_bench.models.mlp_kernel import MLPKernel
from knode_bench.models.physical import NominalModel
from knode_bench.physics.layout import QUADROTOR_LAYOUT, Layout
from knode_bench.physics.ops import Array, Ops, ops_for
from knode_bench.physics.params import VehicleParams

FEATURE_NAMES: tuple[str, ...] = QUADROTOR_LAYOUT.features  # of the default (12-D) layout

# Floors on the normalisation scales, in the features' units: components that barely vary in
# the data (thrust, moments, yaw) would otherwise get huge sensitivities that the MPC
# exploits (prototype finding). m, m/s, rad, rad/s, N, N*m.
SCALE_FLOORS: dict[str, float] = {
    **{n: 1.0 for n in ("x", "y", "z")}, **{n: 0.3 for n in ("vx", "vy", "vz")},
    **{n: 0.05 for n in ("phi", "theta", "psi")}, **{n: 0.3 for n in ("p", "q", "r")},
    **{n: 0.05 for n in ("qx", "qy", "qz", "qw")},  # 1, the quaternion layout (real flights)
    "thrust": 0.3, "mx": 3e-3, "my": 3e-3, "mz": 5e-4,
    **{n: 0.3 for n in ("ax", "ay", "az")},  # m/s^2, acceleration commands of the cascade
}


@dataclass(frozen=True)
class ResidualSpec:
    """Which components the residual reads and writes, and their normalisation."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    in_offset: np.ndarray
    in_scale: np.ndarray
    out_scale: np.ndarray

    def check(self, lay: Layout) -> None:
        """Raise (one line) if a name is not a feature / state of the layout."""
        bad_in = [n for n in self.inputs if n not in lay.features]
        bad_out = [n for n in self.outputs if n not in lay.state]
        if bad_in or bad_out:
            raise ValueError(f"unknown residual inputs {bad_in} / outputs {bad_out}; allowed "
                             f"inputs: {', '.join(lay.features)}; outputs: "
                             f"{', '.join(lay.state)}")

    @classmethod
    def fit(cls, inputs: Sequence[str], outputs: Sequence[str], features: np.ndarray,
            targets: np.ndarray, lay: Layout = QUADROTOR_LAYOUT) -> "ResidualSpec":
        """Normalisation from data: features (K, nx + nu) [x, u], targets (K, n_out)."""
        cls(tuple(inputs), tuple(outputs), np.zeros(0), np.zeros(0), np.zeros(0)).check(lay)
        idx = [lay.features.index(n) for n in inputs]
        f = features[:, idx]
        floors = np.array([SCALE_FLOORS[n] for n in inputs])
        out_scale = np.maximum(np.std(targets, axis=0), 1e-3)
        return cls(tuple(inputs), tuple(outputs), np.mean(f, axis=0),
                   np.maximum(np.std(f, axis=0), floors), out_scale)

    def as_dict(self) -> dict:
        return {"inputs": list(self.inputs), "outputs": list(self.outputs)}


@dataclass(frozen=True)
class ResidualKernel:
    """A residual as the MPC's fast path sees it (see ResidualModel.residual):
    residual[out_idx] = out_scale * core((features[in_idx] - in_offset) / in_scale), with
    features = [x, u] and ``core`` an :class:`MLPKernel`. ``name`` is a C identifier for the
    structure (architecture, which features in, which derivatives out): every trained model
    of that structure shares the compiled code, and its numbers travel at run time as
    :meth:`parameters`."""

    in_idx: tuple[int, ...]
    out_idx: tuple[int, ...]
    in_offset: np.ndarray
    in_scale: np.ndarray
    out_scale: np.ndarray
    core: MLPKernel
    name: str

    def parameters(self) -> np.ndarray:
        """theta (n_parameters,) = [in_offset (k,), in_scale (k,), out_scale (m,), the
        core's parameters]: everything that differs between models of one structure."""
        return np.concatenate([self.in_offset, self.in_scale, self.out_scale,
                               self.core.parameters()])

    @property
    def core_offset(self) -> int:
        """Where the core's parameters start in :meth:`parameters`."""
        return 2 * len(self.in_idx) + len(self.out_idx)

    @property
    def n_parameters(self) -> int:
        return self.core_offset + self.core.n_parameters

    def c_source(self, name: str, literal: bool = False) -> str:
        """The core's C kernel, reading its weights from the whole theta at core_offset."""
        return self.core.c_source(name, literal=literal, offset=self.core_offset)


class ResidualModel(DynamicsModel):
    """A first-principles base model plus a learned residual on chosen derivative components.

    ``base`` is the physics part (default: the 12-D nominal model of Eq. 5); its layout is
    the hybrid model's layout.
    """

    name = "residual"
    train_seconds: Optional[float] = None  # s, from the model file (None: not recorded)

    def __init__(self, vehicle: VehicleParams, spec: ResidualSpec,
                 base: Optional[DynamicsModel] = None) -> None:
        self.vehicle, self.spec = vehicle, spec
        self.base = base if base is not None else NominalModel(vehicle)
        self.layout = self.base.layout
        spec.check(self.layout)
        self._in_idx = [self.layout.features.index(n) for n in spec.inputs]
        self._out_idx = [self.layout.state.index(n) for n in spec.outputs]

    def describe(self) -> dict[str, float]:
        """Scalar facts about the fitted model that explain its behaviour (the train task
        records them as metrics); none by default."""
        return {}

    def normalised_residual(self, ops: Ops, z: Array,
                            numbers: Optional[dict] = None) -> Array:  # pragma: no cover
        """Map normalised features (..., k) to the normalised residual (..., n_out), reading
        the fitted numbers from ``numbers`` (default :meth:`numbers`) where the model has
        them."""
        raise NotImplementedError

    def numbers(self) -> Optional[dict[str, np.ndarray]]:
        """The fitted numbers the residual is written against, by name (each an array or a
        0-d scalar; the normalisation's in_offset, in_scale, out_scale first), or None when
        the residual reads its own attributes (KNODE: its compiled form is the C kernel).
        With them the open-loop step compiles one library per structure and takes the
        numbers as a runtime input (models/parametric.py); the MPC compiles them in."""
        return None

    def parametric_residual(self):
        """The residual as CasADi code with :meth:`numbers` as an input
        (:class:`~knode_bench.models.parametric.ParametricResidual`), built once per model;
        None when :meth:`numbers` is None."""
        if not hasattr(self, "_parametric"):
            from knode_bench.models.parametric import parametric_residual

            self._parametric = parametric_residual(self)
        return self._parametric

    def residual(self, x: Array, u: Array, ops: Optional[Ops] = None,
                 numbers: Optional[dict] = None) -> list:
        """Residual components (list of n_out arrays, state-derivative units); ``numbers``
        (default the model's own) may be CasADi symbols (models/parametric.py)."""
        ops = ops or ops_for(x)
        numbers = numbers if numbers is not None else self.numbers()
        s = numbers if numbers is not None else self.spec_arrays()
        comps = ops.split(x, self.layout.nx) + ops.split(u, self.layout.nu)
        feats = [(comps[i] - s["in_offset"][j]) / s["in_scale"][j]
                 for j, i in enumerate(self._in_idx)]
        z = ops.stack(feats)
        # a residual without numbers() may define normalised_residual(ops, z) (docs/extending.md)
        r = (self.normalised_residual(ops, z) if numbers is None
             else self.normalised_residual(ops, z, numbers))
        parts = ops.split(r, len(self._out_idx))
        return [parts[j] * s["out_scale"][j] for j in range(len(parts))]

    def xdot(self, x: Array, u: Array, ops: Optional[Ops] = None) -> Array:
        ops = ops or ops_for(x)
        base = ops.split(self.base.xdot(x, u, ops), self.layout.nx)
        for j, r in zip(self._out_idx, self.residual(x, u, ops)):
            base[j] = base[j] + r
        return ops.stack(base)

    def casadi_split(self):
        import casadi as ca

        x, u = ca.SX.sym("x", self.layout.nx), ca.SX.sym("u", self.layout.nu)
        nominal = ca.Function("nominal_xdot", [x, u], [self.base.xdot(x, u)])
        parts = [ca.SX(1, 1)] * self.layout.nx
        for j, r in zip(self._out_idx, self.residual(x, u)):
            parts[j] = r
        residual = ca.Function(f"{self.name}_residual", [x, u], [ca.vertcat(*parts)])
        return nominal, residual

    def compiled_core(self) -> Optional[MLPKernel]:
        """C kernel of the map z -> normalised residual, if this residual has one."""
        return None

    def residual_kernel(self) -> Optional[ResidualKernel]:
        core = self.compiled_core()
        if core is None:
            return None
        digest = hashlib.sha256(repr((core.architecture, self._in_idx, self._out_idx,
                                      self.layout.as_dict())).encode()).hexdigest()[:10]
        s = self.spec
        return ResidualKernel(tuple(self._in_idx), tuple(self._out_idx),
                              np.asarray(s.in_offset, float), np.asarray(s.in_scale, float),
                              np.asarray(s.out_scale, float), core,
                              f"mlp_{core.architecture}_{digest}")

    def spec_arrays(self) -> dict[str, np.ndarray]:
        s = self.spec
        return {"in_offset": s.in_offset, "in_scale": s.in_scale, "out_scale": s.out_scale}

    def arrays(self) -> dict[str, np.ndarray]:  # pragma: no cover - abstract
        """Everything the model file's .npz holds (spec_arrays() plus the model's own)."""
        raise NotImplementedError

    def file_meta(self) -> dict:
        """Extra JSON metadata the model needs to rebuild itself from its arrays."""
        return {}

    @classmethod
    def from_arrays(cls, vehicle: VehicleParams, spec: ResidualSpec, arrays: dict,
                    meta: dict, base: DynamicsModel) -> "ResidualModel":  # pragma: no cover
        """Rebuild the model from a model file's arrays and JSON (models/io.py)."""
        raise NotImplementedError


ACTIVATIONS = ("tanh",)


def activation(ops: Ops, name: str):
    """The hidden-layer activation by name (tanh, as in the paper)."""
    table = {"tanh": ops.tanh}
    if name not in table:
        raise ValueError(f"model.architecture.activation={name!r} is not supported; "
                         f"allowed: {', '.join(ACTIVATIONS)}")
    return table[name]


class KNODEModel(ResidualModel):
    """KNODE: the residual is an MLP with tanh hidden layers and a linear output layer."""

    name = "knode"

    def __init__(self, vehicle: VehicleParams, spec: ResidualSpec,
                 layers: Sequence[tuple[np.ndarray, np.ndarray]], act: str = "tanh",
                 name: str = "knode", base: Optional[DynamicsModel] = None) -> None:
        super().__init__(vehicle, spec, base)
        self.layers = list(layers)  # numpy arrays, or torch tensors while training
        self.act = act
        self.name = name
        activation(ops_for(np.zeros(1)), act)  # unknown activations fail here
        # W (m, k); while an ensemble trains, (E, m, k) (training.knode)
        if (tuple(self.layers[0][0].shape)[-1] != len(spec.inputs)
                or tuple(self.layers[-1][0].shape)[-2] != len(spec.outputs)):
            raise ValueError(f"KNODE layer shapes do not match the residual's {len(spec.inputs)} "
                             f"inputs and {len(spec.outputs)} outputs")

    def normalised_residual(self, ops: Ops, z: Array, numbers: Optional[dict] = None) -> Array:
        return mlp_forward(ops, z, self.layers, self.act)

    def compiled_core(self) -> MLPKernel:
        as_np = [tuple(np.asarray(a.detach() if hasattr(a, "detach") else a, float) for a in wb)
                 for wb in self.layers]
        return MLPKernel(as_np, self.act)

    def arrays(self) -> dict[str, np.ndarray]:
        out = self.spec_arrays()
        for k, (W, b) in enumerate(self.layers):
            out[f"W{k}"], out[f"b{k}"] = W, b
        return out

    def file_meta(self) -> dict:
        return {"architecture": {"layers": len(self.layers), "activation": self.act,
                                 "hidden": [int(W.shape[0]) for W, _ in self.layers[:-1]]}}

    @classmethod
    def from_arrays(cls, vehicle, spec, arrays, meta, base) -> "KNODEModel":
        arch = meta["architecture"]
        layers = [(arrays[f"W{k}"], arrays[f"b{k}"]) for k in range(arch["layers"])]
        return cls(vehicle, spec, layers, arch["activation"], meta["name"], base)


def mlp_forward(ops: Ops, z: Array, layers: Sequence, act: str = "tanh") -> Array:
    """tanh MLP: hidden layers with the activation, a linear last layer (any backend)."""
    f = activation(ops, act)
    h = z
    for k, (W, b) in enumerate(layers):
        h = ops.linear(h, W, b)
        if k < len(layers) - 1:
            h = f(h)
    return h


class GPModel(ResidualModel):
    """GP baseline (Eq. 11): nominal + the posterior mean, an explicit kernel sum.

    mean(z) = y_mean + y_std * (c * exp(-|(z - X_i) / l|^2 / 2)) @ alpha, with the training
    inputs X (n, k), ARD length scales l (k,), constant c and weights alpha (n, n_out) of a
    fitted ConstantKernel * RBF GaussianProcessRegressor (normalize_y).
    """

    name = "gp"

    def __init__(self, vehicle: VehicleParams, spec: ResidualSpec, X: np.ndarray,
                 alpha: np.ndarray, length_scale: np.ndarray, constant: float,
                 y_mean: np.ndarray, y_std: np.ndarray, name: str = "gp",
                 base: Optional[DynamicsModel] = None) -> None:
        super().__init__(vehicle, spec, base)
        self.X, self.alpha = np.asarray(X, float), np.asarray(alpha, float)
        self.length_scale = np.broadcast_to(np.asarray(length_scale, float), (self.X.shape[1],)).copy()
        self.constant = float(constant)
        self.y_mean, self.y_std = np.asarray(y_mean, float), np.asarray(y_std, float)
        self.name = name
        self._Xs = self.X / self.length_scale
        self._Xs_sq = np.sum(self._Xs**2, axis=1)
        self._inv_length = 1.0 / self.length_scale

    def describe(self) -> dict[str, float]:
        """``gp_length_scale``: the fitted RBF length scale (median over inputs; inputs are
        normalised to unit std); ``gp_prior_mean``: the norm of the correction the GP gives
        far from all its training points, m/s^2 (the kernel terms vanish there and
        ``normalize_y`` leaves the mean training label: a constant correction, not zero);
        ``gp_label_std``: the norm of the training labels' std, m/s^2."""
        return {"gp_length_scale": float(np.median(self.length_scale)),
                "gp_prior_mean": float(np.linalg.norm(self.y_mean)),
                "gp_label_std": float(np.linalg.norm(self.y_std))}

    def numbers(self) -> dict[str, np.ndarray]:
        """Normalisation, then the posterior mean's numbers in the order
        :meth:`normalised_residual` reads them (Xs = X / l, Xs_sq = |Xs|^2 per point)."""
        return {**self.spec_arrays(), "inv_length": self._inv_length, "Xs": self._Xs,
                "Xs_sq": self._Xs_sq, "constant": self.constant,
                "alpha_T": self.alpha.T, "y_std": self.y_std, "y_mean": self.y_mean}

    def normalised_residual(self, ops: Ops, z: Array, numbers: Optional[dict] = None) -> Array:
        # numpy constants go through ops.const: a bare ndarray times a torch tensor goes
        # through numpy (no autograd, and an error for tensors that require grad)
        n = numbers if numbers is not None else self.numbers()
        zs = z * ops.const(n["inv_length"], z)
        d2 = (ops.sumsq(zs) - 2.0 * ops.linear(zs, n["Xs"], np.zeros(len(self.X)))
              + ops.const(n["Xs_sq"], z))
        k = n["constant"] * ops.exp(-0.5 * d2)
        out = ops.linear(k, n["alpha_T"], np.zeros(self.alpha.shape[1]))
        return out * ops.const(n["y_std"], out) + ops.const(n["y_mean"], out)

    @classmethod
    def from_arrays(cls, vehicle, spec, arrays, meta, base) -> "GPModel":
        return cls(vehicle, spec, arrays["X"], arrays["alpha"], arrays["length_scale"],
                   float(arrays["constant"][0]), arrays["y_mean"], arrays["y_std"],
                   meta["name"], base)

    def arrays(self) -> dict[str, np.ndarray]:
        return {**self.spec_arrays(), "X": self.X, "alpha": self.alpha,
                "length_scale": self.length_scale, "constant": np.array([self.constant]),
                "y_mean": self.y_mean, "y_std": self.y_std}
