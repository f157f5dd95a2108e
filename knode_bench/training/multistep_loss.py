"""A multi-step training loss for KNODE models (real flights): the model rolled open loop
on the recorded inputs for h = 1...H samples from each window's start, the squared errors
summed over h (each state component divided by its group's one-step increment scale, as
the one-step loss does), averaged over windows and components.

Same interface as training.knode.OneStepLoss (``train_knode(..., loss=...)``): ``samples``
gives windows {"x": (N, nx) start states, "u": (N, H, nu) inputs, "y": (N, H, nx) the
recorded states after each input}; ``pairs`` their first steps (for the residual's
normalisation and the loss scale); ``value`` scores a batch.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from knode_bench.config.checks import declare, integer
from knode_bench.training.data import Trajectory


@declare(horizon=integer(1), stride=integer(1))
class MultiStepLoss:
    """Args:
        horizon: H, samples rolled out per window.
        stride: samples between window starts (1: every sample starts one).
    """

    def __init__(self, horizon: int = 10, stride: int = 1) -> None:
        self.horizon, self.stride = int(horizon), int(stride)

    def samples(self, trajs: Sequence[Trajectory], fraction: float = 1.0,
                how: str = "strided", seed: int = 0) -> tuple[dict[str, np.ndarray], float]:
        """Windows of every trajectory (fraction 1 only) and the sample dt in s."""
        if fraction < 1.0:
            raise ValueError(f"data_fraction={fraction} is invalid with a multi-step loss; "
                             "allowed: 1.0")
        H = self.horizon
        xs, us, ys = [], [], []
        for t in trajs:
            starts = np.arange(0, len(t.t) - H, self.stride)
            steps = starts[:, None] + np.arange(H)[None, :]
            xs.append(t.x[starts]), us.append(t.u[steps]), ys.append(t.x[steps + 1])
        dt = float(np.median(np.diff(trajs[0].t)))
        return {"x": np.vstack(xs), "u": np.vstack(us), "y": np.vstack(ys)}, dt

    def pairs(self, samples: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return samples["x"], samples["u"][:, 0], samples["y"][:, 0]

    def value(self, step: Callable, batch: dict, scale):
        """Per-member loss (E,) of {"x": (E, B, nx), "u": (E, B, H, nu), "y": (E, B, H, nx)}:
        the squared scaled errors summed over h, averaged over windows and components."""
        import torch

        x, total = batch["x"], 0.0
        for h in range(batch["u"].shape[-2]):
            x = step(x, batch["u"][..., h, :])
            total = total + torch.mean(((x - batch["y"][..., h, :]) / scale) ** 2, dim=(-2, -1))
        return total
