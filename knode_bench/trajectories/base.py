"""Reference protocol and the speed profile shared by every path.

A reference flies a curve c(phi) with path speed ``speed`` (m/s, the 3-D speed along the
path), reached through a smooth start: the path speed rises as
v(t) = speed * (1 - cos(pi t / T)) / 2 over the ramp time T, so position, velocity and
acceleration are continuous from a hover at c(phi0). A curve is planar (two columns,
flown at the constant ``height``) or 3-D (three columns: the height varies along the path).

A new family is one class (``curve`` and ``phi_of_s``, or ``curve`` alone on
:class:`ArcLengthPath`, which re-parameterises any curve by arc length numerically) plus one
``conf/traj/<name>.yaml`` (docs/extending.md).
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
    """Base for curves c(phi) flown at constant path speed.

    Subclasses define ``curve(phi) -> (c, dc/dphi, d2c/dphi2)``, each (K, 2) for a planar
    curve at ``height`` (m) or (K, 3) for a 3-D curve (its own z), and the parameter phi as
    a function of arc length via ``phi_of_s(s) -> (phi, dphi/ds, d2phi/ds2)``.
    """
    # immutable after __init__ (subclasses: keep it so): one object may serve many jobs
    reusable = True  # (experiments.common.build_node)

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
        if c.shape[1] == 2:  # planar: at constant height
            zero = np.zeros((len(t), 1))
            c = np.column_stack([c, np.full_like(t, self.height)])
            dc, d2c = np.hstack([dc, zero]), np.hstack([d2c, zero])
        phid = dphi * sd
        phidd = d2phi * sd**2 + dphi * sdd
        vel = dc * phid[:, None]
        acc = d2c * phid[:, None] ** 2 + dc * phidd[:, None]
        return ReferenceSample(t=t, pos=c, vel=vel, acc=acc)


class ArcLengthPath(PathReference):
    """A closed curve of period ``lap_phi`` in phi, re-parameterised by arc length
    numerically: a cubic spline of phi(s) through 4096 knots per lap, built from the exact
    |c'(phi)| (2-D or 3-D), so the commanded path speed is exact to ~1e-8. Subclasses
    define ``curve`` only."""

    lap_phi: float = 2 * np.pi  # rad, one lap of the parameter

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        phi = np.linspace(0.0, self.lap_phi, 4097)
        # Simpson-accurate lengths through a fine trapezoid on a 16x denser grid
        fine = np.linspace(0.0, self.lap_phi, 16 * 4096 + 1)
        _, dcf, _ = self.curve(fine)
        speed = np.linalg.norm(dcf, axis=1)
        # scipy's cumulative_trapezoid(speed, fine, initial=0), its arithmetic exactly
        # (without importing scipy.integrate, ~1 s per process)
        sf = np.concatenate([[0.0], np.cumsum(np.diff(fine) * (speed[1:] + speed[:-1]) / 2.0)])
        s = np.interp(phi, fine, sf)
        self.lap_length = float(s[-1])  # m
        from scipy.interpolate import CubicSpline  # ~1 s to import: only for such curves

        self._spline = CubicSpline(s, phi)
        # the phase is a start point on the curve: start the arc length there
        self._s0 = float(np.interp(self.phase % self.lap_phi, phi, s))
        self._phase_laps = self.lap_phi * np.floor(self.phase / self.lap_phi)

    def phi_of_s(self, s):
        s = np.asarray(s, dtype=float)
        laps, rem = np.divmod(s + self._s0, self.lap_length)
        phi = self._spline(rem) + self.lap_phi * laps + self._phase_laps
        return phi, self._spline(rem, 1), self._spline(rem, 2)
