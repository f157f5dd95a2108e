"""The two path families of the paper: circle and lemniscate (of Gerono, a figure eight)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

from knode_bench.trajectories.base import PathReference


class Circle(PathReference):
    """Circle of radius R centred at the origin: c(phi) = R [cos phi, sin phi], phi = phase + s/R."""

    name = "circle"

    def curve(self, phi):
        R = self.radius
        c = R * np.column_stack([np.cos(phi), np.sin(phi)])
        dc = R * np.column_stack([-np.sin(phi), np.cos(phi)])
        return c, dc, -c

    def phi_of_s(self, s):
        s = np.asarray(s, dtype=float)
        return self.phase + s / self.radius, np.full_like(s, 1 / self.radius), np.zeros_like(s)


class Lemniscate(PathReference):
    """Lemniscate of Gerono (figure eight): c(phi) = R [sin phi, sin phi cos phi].

    It spans 2R along x and R along y and passes the origin twice per lap. The path is
    re-parameterised by arc length (a cubic spline of phi(s) through 4096 knots per lap,
    built from the exact |c'(phi)|), so the commanded path speed is exact to ~1e-8.
    """

    name = "lemniscate"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        phi = np.linspace(0.0, 2 * np.pi, 4097)
        _, dc, _ = self.curve(phi)
        s = cumulative_trapezoid(np.linalg.norm(dc, axis=1), phi, initial=0.0)
        # refine: Simpson-accurate lengths through a fine trapezoid on a 16x denser grid
        fine = np.linspace(0.0, 2 * np.pi, 16 * 4096 + 1)
        _, dcf, _ = self.curve(fine)
        sf = cumulative_trapezoid(np.linalg.norm(dcf, axis=1), fine, initial=0.0)
        s = np.interp(phi, fine, sf)
        self.lap_length = float(s[-1])
        self._spline = CubicSpline(s, phi)
        # the phase is a start point on the curve: start the arc length there
        self._s0 = float(np.interp(self.phase % (2 * np.pi), phi, s))
        self._phase_laps = 2 * np.pi * np.floor(self.phase / (2 * np.pi))

    def curve(self, phi):
        R = self.radius
        sp, cp = np.sin(phi), np.cos(phi)
        c = R * np.column_stack([sp, sp * cp])
        dc = R * np.column_stack([cp, cp**2 - sp**2])
        d2c = R * np.column_stack([-sp, -4 * sp * cp])
        return c, dc, d2c

    def phi_of_s(self, s):
        s = np.asarray(s, dtype=float)
        laps, rem = np.divmod(s + self._s0, self.lap_length)
        phi = self._spline(rem) + 2 * np.pi * laps + self._phase_laps
        return phi, self._spline(rem, 1), self._spline(rem, 2)
