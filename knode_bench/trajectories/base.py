"""Reference protocol and the speed profile shared by every path.

A reference flies a planar closed curve c(phi) at constant height with path speed
``speed`` (m/s), reached through a smooth start: the path speed rises as
v(t) = speed * (1 - cos(pi t / T)) / 2 over the ramp time T, so position, velocity and
acceleration are continuous from a hover at c(phi0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from knode_bench.config.checks import declare, enforce, non_negative, number, positive


@dataclass(frozen=True)
class ReferenceSample:
    """Reference at times t (K,): pos, vel, acc of shape (K, 3) in m, m/s, m/s^2."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray


class Reference(Protocol):
    """Anything that gives position/velocity/acceleration at given times."""

    name: str

    def sample(self, t: np.ndarray) -> ReferenceSample: ...


def arc_length_profile(t: np.ndarray, speed: float, ramp_time: float):
    """Path length s (m), speed sdot (m/s), sddot (m/s^2) at times t (s) for the smooth start."""
    t = np.asarray(t, dtype=float)
    T = ramp_time
    if T <= 0:
        return speed * t, np.full_like(t, speed), np.zeros_like(t)
    tc = np.clip(t, 0.0, T)
    s_ramp = speed * (tc / 2.0 - T / (2.0 * np.pi) * np.sin(np.pi * tc / T))
    s = np.where(t < T, s_ramp, speed * T / 2.0 + speed * (t - T))
    sd = np.where(t < T, speed * (1.0 - np.cos(np.pi * tc / T)) / 2.0, speed)
    sdd = np.where(t < T, speed * np.pi / (2.0 * T) * np.sin(np.pi * tc / T), 0.0)
    return s, sd, sdd


@declare(radius=positive("m"), speed=positive("m/s"), height=number("m"), phase=number("rad"),
         ramp_time=non_negative("s"))
class PathReference:
    """Base for planar curves c(phi) at constant height, flown at constant path speed.

    Subclasses define ``curve(phi) -> (c, dc/dphi, d2c/dphi2)`` each (K, 2), and the
    parameter phi as a function of arc length via ``phi_of_s(s) -> (phi, dphi/ds, d2phi/ds2)``.
    """

    name = "path"

    def __init__(self, radius: float, speed: float, height: float = 1.0, phase: float = 0.0,
                 ramp_time: float = 2.0) -> None:
        self.radius, self.speed, self.height = float(radius), float(speed), float(height)
        self.phase, self.ramp_time = float(phase), float(ramp_time)
        enforce(self, "traj")

    def curve(self, phi: np.ndarray):  # pragma: no cover - abstract
        raise NotImplementedError

    def phi_of_s(self, s: np.ndarray):  # pragma: no cover - abstract
        raise NotImplementedError

    def sample(self, t: np.ndarray) -> ReferenceSample:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s, sd, sdd = arc_length_profile(t, self.speed, self.ramp_time)
        phi, dphi, d2phi = self.phi_of_s(s)
        c, dc, d2c = self.curve(phi)
        phid = dphi * sd
        phidd = d2phi * sd**2 + dphi * sdd
        pos = np.column_stack([c, np.full_like(t, self.height)])
        vel = np.column_stack([dc * phid[:, None], np.zeros_like(t)])
        acc = np.column_stack([d2c * phid[:, None] ** 2 + dc * phidd[:, None], np.zeros_like(t)])
        return ReferenceSample(t=t, pos=pos, vel=vel, acc=acc)
