"""The two path families of the paper: circle and lemniscate (of Gerono, a figure eight)."""

from __future__ import annotations

import numpy as np

from knode_bench.trajectories.base import ArcLengthPath, PathReference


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


class Lemniscate(ArcLengthPath):
    """Lemniscate of Gerono (figure eight): c(phi) = R [sin phi, sin phi cos phi].

    It spans 2R along x and R along y and passes the origin twice per lap; flown at exact
    path speed through the arc-length spline of :class:`ArcLengthPath`.
    """

    name = "lemniscate"

    def curve(self, phi):
        R = self.radius
        sp, cp = np.sin(phi), np.cos(phi)
        c = R * np.column_stack([sp, sp * cp])
        dc = R * np.column_stack([cp, cp**2 - sp**2])
        d2c = R * np.column_stack([-sp, -4 * sp * cp])
        return c, dc, d2c
