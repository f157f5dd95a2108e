"""Online KNODE (#16; the paper's future work, cf. Jiahao, Chee, Hsieh 2022): the residual is
refined in flight from the states the vehicle observes, and the new weights are swapped into
the running MPC without recompiling (they are runtime parameters of its compiled step).

Every ``period`` s of simulated flight the learner takes the one-step pairs of the last
``window`` s (every ``stride``-th pair of the plant's samples, with the input that was held)
and runs ``steps`` Adam steps from the weights it flies, of one of two losses (``rule``):
``derivative``, the residual against its finite-difference labels (no physics in the graph:
cheap), or ``rk4``, the offline loss (Eq. 10: one RK4 step of f + Delta_theta, each state's
error over its group's increment std in the window). ``anchor`` pulls the weights (all but
the output bias) back towards the ones the flight started with.
The weights become usable ``delay`` s of simulated time after the update started, as on a
vehicle whose learner needs that long (``make bench`` measures an update's compute). Full
batches, one thread and the simulated clock make the learner deterministic: no wall-clock
thread touches a result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any, Callable, Mapping, Optional

import numpy as np
from knode_bench.config.checks import declare, integer, non_negative, one_of, positive
from knode_bench.integrators import rk4_step
from knode_bench.models.residual import KNODEModel, ResidualSpec
from knode_bench.physics.ops import torch_ops
from knode_bench.plants.base import PlantSegment
from knode_bench.training.knode import increment_scales, residual_labels

STARTS = ("offline", "zero")  # what the online model starts from
LAYERS = ("all", "last")  # which of the MLP's layers the learner refits
RULES = ("rk4", "derivative")  # the loss each update minimises (OnlineSettings.rule)
# The smallest output scale the online network gets, per residual output, in that state's
# derivative unit. Offline, an output's scale is its training residual's std, which can be
# tiny (an angular rate's on a plant without rotational mismatch: the 1e-3 rad/s^2 floor),
# and an Adam step moves the normalised output by ~lr: a change of the plant the size of the
# floors below is then ~1/lr steps away, not 1e4 / lr. The floors are the order of the
# changes the events make: 1 m/s^2 is 10 % of g (a payload of 10 % of the mass), 10 rad/s^2
# what a motor 5 % weak makes on the Crazyflie (0.05 * m g / 4 * l / I_xx ~ 12 rad/s^2).
OUTPUT_FLOORS: dict[str, float] = {
    **{n: 1.0 for n in ("x", "y", "z")},  # m/s (position rates)
    **{n: 1.0 for n in ("vx", "vy", "vz")},  # m/s^2
    **{n: 1.0 for n in ("phi", "theta", "psi")},  # rad/s (Euler-angle rates)
    **{n: 10.0 for n in ("p", "q", "r")},  # rad/s^2
}


@declare(period=positive("s"), window=positive("s"), stride=integer(1), steps=integer(1),
         lr=positive("1"), bias_lr_scale=positive("1"), delay=non_negative("s"),
         start=one_of(*STARTS), rule=one_of(*RULES), layers=one_of(*LAYERS),
         anchor=non_negative("1"), weight_decay=non_negative("1"), threads=integer(1))
@dataclass(frozen=True)
class OnlineSettings:
    """How the online learner refits (config ``model.online``). The defaults are the best of
    a one-seed check of period, window, steps, learning rates, rule, anchor and layers on the
    circle and lemniscate (docs/findings.md); an update's compute must stay below ``delay``
    (``make bench``). ``layers``: ``all`` refits every layer, ``last`` only the output layer.

    ``start``: ``offline`` flies the offline KNODE's weights first; ``zero`` the same network
    with its last layer zeroed (no residual until the first update).
    """

    period: float = 0.25  # s between updates
    window: float = 2.0  # s of recent flight each update fits
    stride: int = 5  # every k-th one-step pair of the window (plant samples)
    steps: int = 50  # Adam steps per update
    lr: float = 1e-2  # Adam step size
    bias_lr_scale: float = 10.0  # the last layer's bias steps bias_lr_scale x lr
    delay: float = 0.25  # s from an update's start until its weights fly (one period)
    start: str = "offline"
    rule: str = "derivative"  # derivative: regress the residual's labels; rk4: Eq. 10
    layers: str = "all"
    anchor: float = 10.0  # weight of the mean squared pull towards the starting weights, 1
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
        first = 0 if settings.layers == "all" else len(self.params) - 2
        for p in self.params[:first]:
            p.requires_grad_(False)
        groups = [{"params": self.params[first:-1]},
                  {"params": self.params[-1:], "lr": settings.lr * settings.bias_lr_scale}]
        # the anchor pulls every fitted weight but the output bias back towards the start
        self.anchored = [(p, p.detach().clone()) for p in self.params[first:-1]]
        self.n_anchored = max(1, sum(int(p.numel()) for p, _ in self.anchored))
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

    def _anchored(self, fit: Any) -> Any:
        """fit + anchor x the mean squared distance of the fitted weights from the start."""
        if not self.settings.anchor:
            return fit
        pull = sum(((p - p0) ** 2).sum() for p, p0 in self.anchored)
        return fit + self.settings.anchor * pull / self.n_anchored

    def _rk4_loss(self, x: np.ndarray, u: np.ndarray, y: np.ndarray) -> Callable[[], Any]:
        """The offline loss (Eq. 10): one RK4 step of f + Delta_theta over each pair, each
        state's error over its group's increment std in the window."""
        import torch

        sigma = increment_scales(y - x, self.model.layout)
        T = [torch.as_tensor(a, dtype=torch.float64) for a in (x, u, y, sigma)]
        ops, dt = torch_ops(), self.sample_dt

        def loss() -> Any:
            pred = rk4_step(lambda xx, uu: self.net.xdot(xx, uu, ops), T[0], T[1], dt)
            return self._anchored(torch.mean(((pred - T[2]) / T[3]) ** 2))
        return loss

    def _derivative_loss(self, x: np.ndarray, u: np.ndarray, y: np.ndarray) -> Callable[[], Any]:
        """The residual regressed on its finite-difference labels (the pair's difference
        quotient minus the nominal derivative at its midpoint, training.knode
        residual_labels), each output over the model's output scale: no integration or
        physics in the graph, so a step costs a fraction of an RK4 one."""
        import torch

        labels = residual_labels(x, u, y, self.sample_dt, self.model.base, self.model.spec.outputs)
        mid = torch.as_tensor(0.5 * (x + y), dtype=torch.float64)
        uu = torch.as_tensor(u, dtype=torch.float64)
        target = torch.as_tensor(labels / self.model.spec.out_scale, dtype=torch.float64)
        scale = torch.as_tensor(self.model.spec.out_scale, dtype=torch.float64)
        ops = torch_ops()

        def loss() -> Any:
            pred = torch.stack(self.net.residual(mid, uu, ops), dim=-1) / scale
            return self._anchored(torch.mean((pred - target) ** 2))
        return loss

    def _update(self, t: float) -> None:
        import torch

        saved = torch.get_num_threads()
        torch.set_num_threads(int(self.settings.threads))
        start = time.perf_counter()
        try:
            x, u, y = self._pairs()
            loss = {"rk4": self._rk4_loss,
                    "derivative": self._derivative_loss}[self.settings.rule](x, u, y)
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


def floored_outputs(spec: ResidualSpec, layers: list) -> tuple[ResidualSpec, list]:
    """The same residual with every output scale raised to its OUTPUT_FLOORS value: the last
    layer is divided by the ratio, so the function is unchanged (to rounding) and only the
    size of a learning step in the output's unit grows."""
    floors = np.array([OUTPUT_FLOORS[n] for n in spec.outputs])
    scale = np.maximum(np.asarray(spec.out_scale, float), floors)
    ratio = np.asarray(spec.out_scale, float) / scale
    W, b = (np.asarray(a, float) for a in layers[-1])
    return (replace(spec, out_scale=scale),
            [tuple(np.asarray(a, float) for a in wb) for wb in layers[:-1]]
            + [(W * ratio[:, None], b * ratio)])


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
    spec, layers = floored_outputs(base.spec, layers)
    model = OnlineKNODEModel(base.vehicle, spec, layers, base.act, name, base.base,
                             online=settings)
    model.source_files = getattr(base, "source_files", ())
    model.train_seconds = getattr(base, "train_seconds", None)
    return model


online_knode.reusable = True  # type: ignore[attr-defined]  # each flight gets its own learner
# its weights are swapped into the compiled residual kernel, which a motor-aware MPC lacks
online_knode.takes_motor = False  # type: ignore[attr-defined]
