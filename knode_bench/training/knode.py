"""KNODE training (paper Sec. III-D): one-step-ahead RK4 prediction, MSE, Adam.

x_hat(t_{i+1}) = RK4(f + Delta_theta, x(t_i), u(t_i), dt) (Eq. 9) for every sample of every
training trajectory, with the recorded input injected; the loss (Eq. 10) is the mean
squared one-step error over all steps and trajectories. Each state component's error is
divided by the std of the one-step increments of its group in the data (increment_scales):
the raw loss at a 2 ms step is ~1e-10, below Adam's eps, and would barely move (prototype
finding). With a single RK4
step, backpropagation through the step is the exact gradient (the adjoint method of the
paper gives the same gradient for this discretisation). The best checkpoint on the
validation trajectories is kept.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

from knode_bench.config.checks import declare, integer, non_negative, positive
from knode_bench.integrators import rk4_step
from knode_bench.models.residual import KNODEModel, ResidualSpec
from knode_bench.models.base import DynamicsModel
from knode_bench.models.physical import NominalModel
from knode_bench.physics.layout import QUADROTOR_LAYOUT, Layout
from knode_bench.physics.ops import torch_ops
from knode_bench.physics.params import VehicleParams
from knode_bench.training.data import Dataset, Trajectory

log = logging.getLogger(__name__)


@declare(epochs=integer(1), lr=positive("1"), lr_final=positive("1"), batch_size=integer(0),
         val_every=integer(1), weight_decay=non_negative("1"), last_layer_init=non_negative("1"),
         threads=integer(1))
@dataclass(frozen=True)
class KNODETraining:
    """Optimiser settings; lr decays by cosine to lr_final over the epochs.

    ``threads``: torch's intra-op threads while training. One by default: the networks are
    small, so a second thread costs more than it gives, and a sweep already runs one job
    per core (two threads per job oversubscribe the machine). The thread count moves the
    trained weights at rounding level (~1e-14 after 10 epochs), so it is part of the
    model's training setup.
    """

    epochs: int = 100
    lr: float = 3e-2
    lr_final: float = 1e-5
    batch_size: int = 1000  # 0 = full batch
    val_every: int = 5
    weight_decay: float = 0.0
    last_layer_init: float = 0.1
    threads: int = 1


@dataclass
class TrainResult:
    model: KNODEModel
    history: list = field(default_factory=list)  # (epoch, train_loss, val_loss)
    best_val: float = float("inf")
    seconds: float = 0.0


def pairs(trajs: Sequence[Trajectory]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """One-step pairs (x_i, u_i) -> x_{i+1} over all trajectories, and the sample dt."""
    xs = np.vstack([t.x[:-1] for t in trajs])
    us = np.vstack([t.u[:-1] for t in trajs])
    ys = np.vstack([t.x[1:] for t in trajs])
    dt = float(np.median(np.diff(trajs[0].t)))
    return xs, us, ys, dt


SUBSAMPLES = ("strided", "random", "prefix")  # how a data fraction is drawn (Table I)
BUDGETS = ("steps", "epochs")  # what a data fraction keeps from the full data's training


def fraction_pairs(trajs: Sequence[Trajectory], fraction: float, how: str,
                   seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The one-step pairs of a fraction of every trajectory (x, u, y (N, .), sample dt s).

    ``strided``: every k-th pair over the whole flight (k = 1 / fraction; pairs, not samples,
    so the one-step time step stays the recorded one); ``random``: round(fraction * n) pairs
    of each flight drawn without replacement by a generator seeded with ``seed``;
    ``prefix``: the first fraction of each flight's samples (mostly the take-off ramp for
    small fractions). fraction = 1 gives every pair whatever ``how`` is.
    """
    if how not in SUBSAMPLES:
        raise ValueError(f"subsample={how} is invalid; allowed: {', '.join(SUBSAMPLES)}")
    if fraction >= 1.0:
        return pairs(trajs)
    if how == "prefix":
        return pairs([Trajectory(t.traj_id, t.split, t.radius, t.speed,
                                 *(a[: max(2, int(len(a) * fraction))] for a in (t.t, t.x, t.u)))
                      for t in trajs])
    gen = np.random.default_rng(int(seed))
    xs, us, ys = [], [], []
    for t in trajs:
        n = len(t.t) - 1
        k = max(1, int(round(fraction * n)))
        idx = (np.round(np.arange(k) / fraction).astype(int).clip(0, n - 1) if how == "strided"
               else np.sort(gen.choice(n, size=k, replace=False)))
        xs.append(t.x[idx]), us.append(t.u[idx]), ys.append(t.x[idx + 1])
    return np.vstack(xs), np.vstack(us), np.vstack(ys), float(np.median(np.diff(trajs[0].t)))


def epochs_for(cfg: "KNODETraining", n_full: int, n: int, budget: str) -> tuple[int, int]:
    """(epochs, val_every) for n training pairs: ``epochs`` keeps cfg's; ``steps`` scales
    both so that n pairs get the gradient steps (and validations) that n_full pairs get."""
    if budget not in BUDGETS:
        raise ValueError(f"budget={budget} is invalid; allowed: {', '.join(BUDGETS)}")
    if budget == "epochs" or n >= n_full:
        return int(cfg.epochs), int(cfg.val_every)

    def batches(m: int) -> int:
        return 1 if cfg.batch_size <= 0 else -(-m // min(cfg.batch_size, m))

    scale = batches(n_full) / batches(n)
    return max(1, int(round(cfg.epochs * scale))), max(1, int(round(cfg.val_every * scale)))


def increment_scales(increments: np.ndarray, lay: Layout = QUADROTOR_LAYOUT) -> np.ndarray:
    """Per-component loss scale (nx,): the largest one-step increment std of its group.

    Normalising by the data's increment std lifts the 2 ms loss far above Adam's eps; doing
    it per group (position, velocity, angles, rates) rather than per component keeps the
    nearly constant components (z, vz, yaw, yaw rate: stds 30-300x smaller) from dominating
    the loss with their tiny errors.
    """
    std = np.std(increments, axis=0)
    out = np.empty_like(std)
    for group in lay.groups:
        out[group] = max(float(np.max(std[group])), 1e-12)
    return out


def residual_labels(x, u, y, dt, base: DynamicsModel, outputs: Sequence[str]) -> np.ndarray:
    """Finite-difference residual (true - base-model derivative) on the output components."""
    fd = (y - x) / dt
    mid = 0.5 * (x + y)
    res = fd - base.xdot(mid, u)
    return res[:, [base.layout.state.index(n) for n in outputs]]


class OneStepLoss:
    """The paper's loss (Eq. 10): the mean squared one-step RK4 error, each state component
    divided by its group's increment scale (:func:`increment_scales`).

    A training loss is pluggable (``train_knode(..., loss=...)``): it says which samples a
    flight gives (:meth:`samples`: arrays with the sample on axis 0) and how a batch of them
    scores a predictor (:meth:`value`); a multi-step loss gives windows of recorded inputs
    and states instead of pairs. The state layout is the base model's.
    """

    def samples(self, trajs: Sequence[Trajectory], fraction: float = 1.0,
                how: str = "strided", seed: int = 0) -> tuple[dict[str, np.ndarray], float]:
        """{"x": (N, nx), "u": (N, nu), "y": (N, nx)} one-step pairs of a fraction of the
        flights (:func:`fraction_pairs`), and the sample dt in s."""
        x, u, y, dt = fraction_pairs(trajs, fraction, how, seed)
        return {"x": x, "u": u, "y": y}, dt

    def pairs(self, samples: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, u, y) one-step pairs of :meth:`samples`' output, on which the residual's
        normalisation and the loss scale are fitted (a multi-step loss takes them from
        its windows)."""
        return samples["x"], samples["u"], samples["y"]

    def value(self, step: Callable, batch: dict, scale):
        """Per-member loss (E,) of a batch {"x": (E, B, nx), "u": (E, B, nu), "y": ...};
        ``step(x, u)`` is one RK4 step of every member's model, ``scale`` (E, 1, nx)."""
        import torch

        return torch.mean(((step(batch["x"], batch["u"]) - batch["y"]) / scale) ** 2,
                          dim=(-2, -1))


def _init_layers(sizes: Sequence[int], gen, last_layer_init: float) -> list:
    """Initial (W (m, k), b (m,)) per layer: W uniform in +-1/sqrt(k) (the last layer scaled
    by ``last_layer_init``), b zero; drawn from ``gen`` in layer order."""
    import torch

    layers = []
    for k in range(len(sizes) - 1):
        bound = 1.0 / np.sqrt(sizes[k])
        W = (torch.rand(sizes[k + 1], sizes[k], generator=gen, dtype=torch.float64) * 2 - 1) * bound
        if k == len(sizes) - 2:
            W = W * last_layer_init
        layers.append((W, torch.zeros(sizes[k + 1], dtype=torch.float64)))
    return layers


def train_knode(data: Dataset, vehicle: VehicleParams, inputs: Sequence[str],
                outputs: Sequence[str], hidden: Sequence[int], act: str,
                cfg: KNODETraining, seed: int, name: str = "knode",
                progress: Optional[Callable[[int, int, str], None]] = None,
                fraction: float = 1.0, base: Optional[DynamicsModel] = None,
                subsample: str = "strided", budget: str = "steps",
                loss: Optional[OneStepLoss] = None) -> TrainResult:
    """Train a KNODE model on data's train split, validating on its val split.

    ``base``: the physics part (default the 12-D nominal model); its layout must be the
    dataset's. ``fraction`` < 1 (Table I): train on that fraction of every flight's pairs,
    drawn as ``subsample`` says (:func:`fraction_pairs`), with the full data's gradient
    steps (``budget="steps"``) or its epochs (``"epochs"``, fewer steps). One seed is an
    ensemble of one (:func:`train_knode_ensemble`).
    """
    return train_knode_ensemble(data, vehicle, inputs, outputs, hidden, act, cfg, [seed], name,
                                progress, fraction, base, subsample, budget, loss)[0]


def train_knode_ensemble(data: Dataset, vehicle: VehicleParams, inputs: Sequence[str],
                         outputs: Sequence[str], hidden: Sequence[int], act: str,
                         cfg: KNODETraining, seeds: Sequence[int], name: str = "knode",
                         progress: Optional[Callable[[int, int, str], None]] = None,
                         fraction: float = 1.0, base: Optional[DynamicsModel] = None,
                         subsample: str = "strided", budget: str = "steps",
                         loss: Optional[OneStepLoss] = None) -> list[TrainResult]:
    """Train one KNODE model per seed together, as one vectorised ensemble.

    Member e is exactly the training :func:`train_knode` gives for ``seeds[e]``: its own
    generator (initial weights, then each epoch's batch order), its own data draw and
    normalisation, its own best checkpoint; the members share only the arithmetic. Every
    tensor carries the member on axis 0 ((E, B, nx) states, (E, m, k) weights), the loss is
    the sum of the members' losses (so each member's gradient is its own), each member's
    layer products run on their own (Ops.linear: the same kernels as a lone model's; a
    batched product would round differently) and Adam is elementwise. A member equals its
    lone training, and a lone training the code before ensembles, bit for bit here
    (tests/training/test_ensemble.py holds 1e-12). Returns one TrainResult per seed, in order; each
    one's ``seconds`` is the ensemble's wall time divided by the number of members.
    """
    import torch  # here, not at import: a run with no KNODE to train never loads torch
    import torch._dynamo  # noqa: F401  the first optimizer of a process loads it (~2 s): not training

    base = base if base is not None else NominalModel(vehicle)
    loss = loss if loss is not None else OneStepLoss()
    start = time.perf_counter()
    saved_threads = torch.get_num_threads()
    torch.set_num_threads(int(cfg.threads))
    try:
        return _train(data, vehicle, inputs, outputs, hidden, act, cfg, [int(s) for s in seeds],
                      name, progress, fraction, base, start, subsample, budget, loss)
    finally:
        torch.set_num_threads(saved_threads)


def _stacked(arrays: Sequence[np.ndarray]):
    """(E, ...) float64 tensor of per-member arrays of one shape."""
    import torch

    return torch.as_tensor(np.stack(arrays), dtype=torch.float64)


def _train(data, vehicle, inputs, outputs, hidden, act, cfg, seeds, name, progress, fraction,
           base, start, subsample, budget, loss) -> list[TrainResult]:
    import torch

    E = len(seeds)
    gens = [torch.Generator().manual_seed(s) for s in seeds]
    train = data.trajectories("train")
    members = [loss.samples(train, fraction, subsample, s) for s in seeds]
    dt = members[0][1]
    n = len(members[0][0]["x"])
    epochs, val_every = epochs_for(cfg, sum(len(t.t) - 1 for t in train), n, budget)
    val, _ = loss.samples(data.trajectories("val"))
    specs, sigmas = [], []
    for samples, _ in members:
        x, u, y = loss.pairs(samples)
        labels = residual_labels(x, u, y, dt, base, outputs)
        specs.append(ResidualSpec.fit(inputs, outputs, np.hstack([x, u]), labels, base.layout))
        sigmas.append(increment_scales(y - x, base.layout))
    # the normalisation per member: for component j an (E, 1) column of every member's,
    # which broadcasts against (E, B) components in ResidualModel.residual (a list: its
    # items are read per component at every evaluation, a tensor would index each time)
    spec = ResidualSpec(specs[0].inputs, specs[0].outputs,
                        *(list(_stacked([getattr(s, a) for s in specs]).T[..., None])
                          for a in ("in_offset", "in_scale", "out_scale")))
    sizes = [len(inputs), *hidden, len(outputs)]
    inits = [_init_layers(sizes, g, cfg.last_layer_init) for g in gens]
    layers = [(torch.stack([m[k][0] for m in inits]).requires_grad_(),  # W (E, m, k)
               torch.stack([m[k][1] for m in inits])[:, None, :].requires_grad_())  # b (E, 1, m)
              for k in range(len(sizes) - 1)]
    params = [p for layer in layers for p in layer]
    net = KNODEModel(vehicle, spec, layers, act, name, base)  # torch parameters while training
    ops = torch_ops()

    def step(xb, ub):
        return rk4_step(lambda xx, uu: net.xdot(xx, uu, ops), xb, ub, dt)

    T = {key: _stacked([m[0][key] for m in members]) for key in members[0][0]}
    V = {key: torch.as_tensor(v, dtype=torch.float64).expand(E, *v.shape)
         for key, v in val.items()}
    scale = _stacked(sigmas)[:, None, :]  # (E, 1, nx): each member's own data's
    opt = torch.optim.Adam(params, lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(1, epochs),
                                                       eta_min=cfg.lr_final)
    bs = n if cfg.batch_size <= 0 else min(cfg.batch_size, n)
    rows = torch.arange(E)[:, None]
    history = [[] for _ in seeds]
    best, best_state = [float("inf")] * E, [None] * E
    for epoch in range(1, epochs + 1):
        perm = (torch.stack([torch.randperm(n, generator=g) for g in gens]) if bs < n
                else torch.arange(n).expand(E, n))
        total = np.zeros(E)
        for i in range(0, n, bs):
            idx = perm[:, i:i + bs]
            opt.zero_grad()
            per_member = loss.value(step, {key: v[rows, idx] for key, v in T.items()}, scale)
            per_member.sum().backward()
            opt.step()
            total += per_member.detach().numpy() * idx.shape[1]
        sched.step()
        if epoch % val_every == 0 or epoch == epochs:
            with torch.no_grad():
                vals = loss.value(step, V, scale).numpy()
            for e in range(E):
                history[e].append((epoch, total[e] / n, float(vals[e])))
                if vals[e] < best[e]:
                    best[e] = float(vals[e])
                    best_state[e] = [(W[e].detach().clone(), b[e, 0].detach().clone())
                                     for W, b in layers]
            if progress is not None:
                progress(epoch, epochs, f"train {np.mean(total) / n:.3e} val "
                         f"{np.mean(vals):.3e} best {np.mean(best):.3e}")
    seconds = (time.perf_counter() - start) / E
    out = []
    for e in range(E):
        final = [(W.numpy(), b.numpy()) for W, b in best_state[e]]
        out.append(TrainResult(KNODEModel(vehicle, specs[e], final, act, name, base),
                               history[e], best[e], seconds))
    return out

