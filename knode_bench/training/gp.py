"""GP baseline fit (paper Sec. III-E, IV-A): scikit-learn GPR, ConstantKernel x RBF, 80 points.

Inputs [x, u] (or the configured subset), normalised like the KNODE's; labels the residual
state derivative Delta xdot = xdot_true - f(x, u) on the configured components, with
xdot_true from central differences of the recorded states, as a robot would compute it.
The points are taken at regular intervals, shifted to the middle of a zero-order-hold
interval so that the central difference does not straddle an input change.
"""

from __future__ import annotations

import time
import warnings
from typing import Sequence

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

from typing import Optional

from knode_bench.models.base import DynamicsModel
from knode_bench.models.physical import NominalModel
from knode_bench.models.residual import GPModel, ResidualSpec
from knode_bench.physics.params import VehicleParams
from knode_bench.training.data import Dataset


def gp_training_points(data: Dataset, base: DynamicsModel, outputs: Sequence[str],
                       n_points: int, hold_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """n_points (features (n, nx + nu), labels (n, n_out)) at regular intervals (train split)."""
    feats, labels = [], []
    trajs = data.trajectories("train")
    per = max(1, n_points // len(trajs))
    out_idx = [base.layout.state.index(n) for n in outputs]
    for k, tr in enumerate(trajs):
        m = per if k < len(trajs) - 1 else n_points - per * (len(trajs) - 1)
        dt = float(np.median(np.diff(tr.t)))
        idx = np.linspace(1, len(tr.t) - 2, m).astype(int)
        idx = (idx // hold_samples) * hold_samples + hold_samples // 2  # mid-hold samples
        idx = np.clip(idx, 1, len(tr.t) - 2)
        xdot = (tr.x[idx + 1] - tr.x[idx - 1]) / (2 * dt)
        res = xdot - base.xdot(tr.x[idx], tr.u[idx])
        feats.append(np.hstack([tr.x[idx], tr.u[idx]]))
        labels.append(res[:, out_idx])
    return np.vstack(feats), np.vstack(labels)


def fit_gp(data: Dataset, vehicle: VehicleParams, inputs: Sequence[str], outputs: Sequence[str],
           n_points: int, restarts: int, seed: int, hold_samples: int,
           name: str = "gp", ard: bool = False, base: Optional[DynamicsModel] = None,
           ) -> tuple[GPModel, float, GaussianProcessRegressor]:
    """Fit the GP; returns the model, the fit time in s and the fitted regressor.

    ``ard=False``: one RBF length scale for all (normalised) inputs, scikit-learn's default
    and the paper's "constant x RBF" kernel; ``ard=True``: one length scale per input.
    """
    start = time.perf_counter()
    base = base if base is not None else NominalModel(vehicle)
    lay = base.layout
    F, Y = gp_training_points(data, base, outputs, n_points, hold_samples)
    spec = ResidualSpec.fit(inputs, outputs, F, Y, lay)
    spec = ResidualSpec(spec.inputs, spec.outputs, spec.in_offset, spec.in_scale,
                        np.ones(len(outputs)))  # the GP de-normalises its own targets
    Z = (F[:, [lay.features.index(n) for n in inputs]] - spec.in_offset) / spec.in_scale
    length = np.ones(Z.shape[1]) if ard else 1.0
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * RBF(length, (1e-2, 1e3))
    gpr = GaussianProcessRegressor(kernel, alpha=1e-6, normalize_y=True,
                                   n_restarts_optimizer=restarts, random_state=int(seed))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        gpr.fit(Z, Y)
    k = gpr.kernel_
    alpha = np.asarray(gpr.alpha_).reshape(len(Z), -1)
    model = GPModel(vehicle, spec, Z, alpha, np.atleast_1d(k.k2.length_scale), k.k1.constant_value,
                    np.atleast_1d(gpr._y_train_mean), np.atleast_1d(gpr._y_train_std), name,
                    base)
    return model, time.perf_counter() - start, gpr
