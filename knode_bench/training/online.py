"""Online KNODE (#16; the paper's future work, cf. Jiahao, Chee, Hsieh 2022): the residual is
refined in flight from the states the vehicle observes, and the new weights are swapped into
the running MPC without recompiling (they are runtime parameters of its compiled step).

Every ``period`` s of simulated flight the learner takes the one-step pairs of the last
``window`` s (every ``stride``-th pair of the plant's samples, with the input that was held)
and runs ``steps`` Adam steps of the offline loss (Eq. 10: one RK4 step of f + Delta_theta,
each state's error over its group's increment std in the window) from the weights it flies.
The weights become usable ``delay`` s of simulated time after the update started, as on a
vehicle whose learner needs that long (``make bench`` measures an update's compute). Full
batches, one thread and the simulated clock make the learner deterministic: no wall-clock
thread touches a result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Mapping, Optional

import numpy as np
from knode_bench.config.checks import declare, integer, non_negative, one_of, positive
from knode_bench.integrators import rk4_step
from knode_bench.models.residual import KNODEModel
from knode_bench.physics.ops import torch_ops
from knode_bench.plants.base import PlantSegment
from knode_bench.training.knode import increment_scales

STARTS = ("offline", "zero")  # what the online model starts from


@declare(period=positive("s"), window=positive("s"), stride=integer(1), steps=integer(1),
         lr=positive("1"), bias_lr_scale=positive("1"), delay=non_negative("s"),
         start=one_of(*STARTS),
         weight_decay=non_negative("1"), threads=integer(1))
@dataclass(frozen=True)
class OnlineSettings:
    """How the online learner refits (config ``model.online``). The defaults are the best of
    a one-seed check of period, window, steps, learning rates and delay on the circle
    (docs/findings.md); an update's compute must stay below ``delay`` (``make bench``).

    ``start``: ``offline`` flies the offline KNODE's weights first; ``zero`` the same network
    with its last layer zeroed (no residual until the first update).
    """

    period: float = 0.25  # s between updates
    window: float = 2.0  # s of recent flight each update fits
    stride: int = 5  # every k-th one-step pair of the window (plant samples)
    steps: int = 20  # Adam steps per update
    lr: float = 1e-2  # Adam step size
    bias_lr_scale: float = 10.0  # the last layer's bias steps bias_lr_scale x lr
    delay: float = 0.25  # s from an update's start until its weights fly (one period)
    start: str = "offline"
    weight_decay: float = 0.0
    threads: int = 1  # torch threads while updating (one: sweeps run a job per core)


class OnlineKNODEModel(KNODEModel):
    """A KNODE model that flies with an online learner (:meth:`adapter`, one per flight)."""

    def __init__(self, *args: Any, online: Optional[OnlineSettings] = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.online = online if online is not None else OnlineSettings()

    def adapter(self, sample_dt: float) -> "OnlineLearner":
        """A fresh learner for one flight over a plant sampled every ``sample_dt`` s."""
        return OnlineLearner(self, self.online, sample_dt)


class OnlineLearner:
    """Collects a flight's plant samples and refits the model's MLP on the recent ones.

    ``observe`` after every control interval; ``parameters_at(t)`` before every MPC step:
    the newest weights that are usable at t (``ResidualKernel.parameters()`` layout), or None
    when nothing new is. ``log``: one row per update (time, pairs, loss before and after,
    compute seconds, when its weights fly).
    """

    def __init__(self, model: KNODEModel, settings: OnlineSettings, sample_dt: float) -> None:
        import torch

        self.model, self.settings, self.sample_dt = model, settings, float(sample_dt)
        self.params = [torch.tensor(np.asarray(a, float), dtype=torch.float64,
                                    requires_grad=True) for wb in model.layers for a in wb]
        self.net = KNODEModel(model.vehicle, model.spec, list(zip(self.params[::2],
                                                                  self.params[1::2])),
                              model.act, model.name, model.base)
        # the last layer's bias, the network's constant offset, may take larger steps: a
        # change of the plant shifts the residual by more than lr per step allows
        groups = [{"params": self.params[:-1]},
                  {"params": self.params[-1:], "lr": settings.lr * settings.bias_lr_scale}]
        self.opt = torch.optim.Adam(groups, lr=settings.lr, weight_decay=settings.weight_decay)
        self._x: list[np.ndarray] = []  # per interval: samples (k+1, nx) incl. the start
        self._u: list[np.ndarray] = []
        self._t: list[float] = []  # the interval's end time
        self.next_update = settings.period
        self.pending: list[tuple[float, np.ndarray]] = []  # (usable from t, theta)
        self.log: list[dict] = []

    def theta(self) -> np.ndarray:
        """The weights being fitted, in the compiled step's layout."""
        layers = [(W.detach().numpy().copy(), b.detach().numpy().copy())
                  for W, b in zip(self.params[::2], self.params[1::2])]
        return KNODEModel(self.model.vehicle, self.model.spec, layers, self.model.act,
                          self.model.name, self.model.base).residual_kernel().parameters()

    def observe(self, t0: float, x0: np.ndarray, u: np.ndarray, seg: PlantSegment) -> None:
        """The plant went from x0 (nx,) at t0 through seg's samples with u (nu,) held."""
        self._x.append(np.vstack([np.asarray(x0, float)[None], seg.x]))
        self._u.append(np.asarray(u, float))
        self._t.append(float(seg.t[-1]))
        while self._t and self._t[0] <= seg.t[-1] - self.settings.window + 1e-9:
            self._x.pop(0), self._u.pop(0), self._t.pop(0)
        if seg.t[-1] >= self.next_update - 1e-9:
            self._update(float(seg.t[-1]))
            self.next_update += self.settings.period

    def parameters_at(self, t: float) -> Optional[np.ndarray]:
        ready = [th for when, th in self.pending if when <= t + 1e-9]
        self.pending = [(when, th) for when, th in self.pending if when > t + 1e-9]
        return ready[-1] if ready else None

    def _pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xs, us, ys = [], [], []
        for x, u in zip(self._x, self._u):
            xs.append(x[:-1]), ys.append(x[1:]), us.append(np.repeat(u[None], len(x) - 1, 0))
        k = self.settings.stride
        return np.vstack(xs)[::k], np.vstack(us)[::k], np.vstack(ys)[::k]

    def _update(self, t: float) -> None:
        import torch

        saved = torch.get_num_threads()
        torch.set_num_threads(int(self.settings.threads))
        start = time.perf_counter()
        try:
            x, u, y = self._pairs()
            sigma = increment_scales(y - x, self.model.layout)
            T = [torch.as_tensor(a, dtype=torch.float64) for a in (x, u, y, sigma)]
            ops, dt = torch_ops(), self.sample_dt

            def loss() -> Any:
                pred = rk4_step(lambda xx, uu: self.net.xdot(xx, uu, ops), T[0], T[1], dt)
                return torch.mean(((pred - T[2]) / T[3]) ** 2)

            with torch.no_grad():
                before = float(loss())
            for _ in range(self.settings.steps):
                self.opt.zero_grad()
                value = loss()
                value.backward()
                self.opt.step()
            with torch.no_grad():
                after = float(loss())
        finally:
            torch.set_num_threads(saved)
        theta = self.theta()
        ready = t + self.settings.delay
        self.pending.append((ready, theta))
        self.log.append({"t": t, "pairs": len(x), "loss_before": before, "loss_after": after,
                         "compute_s": time.perf_counter() - start, "usable_at": ready})


def zeroed(model: KNODEModel) -> list[tuple[np.ndarray, np.ndarray]]:
    """The model's layers with the last one zeroed: the same network with no residual."""
    layers = [(np.asarray(W, float), np.asarray(b, float)) for W, b in model.layers]
    W, b = layers[-1]
    return layers[:-1] + [(np.zeros_like(W), np.zeros_like(b))]


def online_knode(name: str, offline: Mapping, online: Mapping,
                 progress: bool = True) -> OnlineKNODEModel:
    """The offline KNODE of ``offline`` (a model=knode-like node: trained or reused from the
    cache under its own name) with the online learner of ``online`` (:class:`OnlineSettings`)."""
    from hydra.utils import instantiate

    from knode_bench.training.build import knode_model

    node = {k: v for k, v in offline.items() if not str(k).startswith("_") and k != "display"}
    base = knode_model(**node, progress=progress)
    settings = online if isinstance(online, OnlineSettings) else instantiate(online)
    layers = base.layers if settings.start == "offline" else zeroed(base)
    model = OnlineKNODEModel(base.vehicle, base.spec, layers, base.act, name, base.base,
                             online=settings)
    model.source_files = getattr(base, "source_files", ())
    model.train_seconds = getattr(base, "train_seconds", None)
    return model


online_knode.reusable = True  # type: ignore[attr-defined]  # each flight gets its own learner
