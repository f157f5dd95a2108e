"""Path families with vertical motion (#14): a helix, a circle whose height waves, a
figure eight in a tilted plane and a trefoil with a vertical wave.

``radius`` and ``speed`` mean what they mean for the paper's two families: ``radius`` (m)
sizes the curve in the plane (the circle's radius; the lemniscate's half length; the
trefoil's outer radius), ``speed`` (m/s) is the 3-D speed along the path, exact for every
family here (the helix analytically, the others through :class:`ArcLengthPath`'s arc-length
spline, to ~1e-8). Each starts at hover at ``c(phase)`` with the shared smooth start, at
``height`` (m) plus the family's own height offset there.
"""

from __future__ import annotations

import numpy as np

from knode_bench.config.checks import declare, in_range, integer
from knode_bench.trajectories.base import ArcLengthPath, PathReference


@declare(climb_deg=in_range(-45.0, 45.0, "deg"))
class Helix(PathReference):
    """Climb (or, with a negative angle, descent) along a helix of radius R:
    c(phi) = [R cos phi, R sin phi, height + R tan(g) (phi - phase)], climb angle g, so the
    vertical speed is speed * sin(g) and the horizontal speed * cos(g), both exact; the
    height grows without bound (a 20 s flight at 1 m/s and 15 deg climbs 4.9 m after its
    ramp)."""

    name = "helix"

    def __init__(self, radius: float, speed: float, climb_deg: float = 15.0,
                 **kwargs) -> None:
        self.climb_deg = float(climb_deg)
        super().__init__(radius, speed, **kwargs)
        self._tan = float(np.tan(np.radians(self.climb_deg)))

    def curve(self, phi):
        R = self.radius
        cp, sp = np.cos(phi), np.sin(phi)
        c = np.column_stack([R * cp, R * sp, self.height + R * self._tan * (phi - self.phase)])
        dc = np.column_stack([-R * sp, R * cp, np.full_like(phi, R * self._tan)])
        d2c = np.column_stack([-R * cp, -R * sp, np.zeros_like(phi)])
        return c, dc, d2c

    def phi_of_s(self, s):
        s = np.asarray(s, dtype=float)
        rate = np.cos(np.radians(self.climb_deg)) / self.radius  # rad per m of path
        return self.phase + rate * s, np.full_like(s, rate), np.zeros_like(s)


@declare(dz=in_range(0.0, 5.0, "m"), waves=integer(1))
class WavyCircle(ArcLengthPath):
    """A circle whose height changes along the path:
    c(phi) = [R cos phi, R sin phi, height + dz sin(k phi)], k = ``waves`` per lap; the
    steepest slope is atan(k dz / R) (r = 2 m, dz = 0.5 m, k = 2: 27 deg)."""

    name = "wavy_circle"

    def __init__(self, radius: float, speed: float, dz: float = 0.5, waves: int = 2,
                 **kwargs) -> None:
        self.dz, self.waves = float(dz), waves
        super().__init__(radius, speed, **kwargs)

    def curve(self, phi):
        R, A, k = self.radius, self.dz, self.waves
        cp, sp = np.cos(phi), np.sin(phi)
        c = np.column_stack([R * cp, R * sp, self.height + A * np.sin(k * phi)])
        dc = np.column_stack([-R * sp, R * cp, A * k * np.cos(k * phi)])
        d2c = np.column_stack([-R * cp, -R * sp, -A * k**2 * np.sin(k * phi)])
        return c, dc, d2c


@declare(tilt_deg=in_range(0.0, 60.0, "deg"))
class TiltedLemniscate(ArcLengthPath):
    """The paper's lemniscate of Gerono in a plane tilted by a about the y axis (its long
    axis climbs): c(phi) = [R cos(a) sin phi, R sin phi cos phi, height + R sin(a) sin phi];
    the height spans +-R sin(a) (r = 4 m, 20 deg: +-1.37 m)."""

    name = "tilted_lemniscate"

    def __init__(self, radius: float, speed: float, tilt_deg: float = 20.0,
                 **kwargs) -> None:
        self.tilt_deg = float(tilt_deg)
        a = np.radians(self.tilt_deg)
        self._ca, self._sa = float(np.cos(a)), float(np.sin(a))
        super().__init__(radius, speed, **kwargs)

    def curve(self, phi):
        R, ca, sa = self.radius, self._ca, self._sa
        sp, cp = np.sin(phi), np.cos(phi)
        c = np.column_stack([R * ca * sp, R * sp * cp, self.height + R * sa * sp])
        dc = np.column_stack([R * ca * cp, R * (cp**2 - sp**2), R * sa * cp])
        d2c = np.column_stack([-R * ca * sp, -4 * R * sp * cp, -R * sa * sp])
        return c, dc, d2c


@declare(dz=in_range(0.0, 5.0, "m"))
class Trefoil(ArcLengthPath):
    """A three-lobed closed path with a vertical wave, the trefoil knot with its height
    scaled to ``dz``: c(phi) = [b (sin phi + 2 sin 2phi), b (cos phi - 2 cos 2phi),
    height - dz sin 3phi], b = R/3, so its plan lies between the radii R/3 and R; its
    heading turns twice per lap and its curvature stays below ~2.5/R."""

    name = "trefoil"

    def __init__(self, radius: float, speed: float, dz: float = 0.5, **kwargs) -> None:
        self.dz = float(dz)
        super().__init__(radius, speed, **kwargs)

    def curve(self, phi):
        b, A = self.radius / 3.0, self.dz
        s1, c1, s2, c2 = np.sin(phi), np.cos(phi), np.sin(2 * phi), np.cos(2 * phi)
        s3, c3 = np.sin(3 * phi), np.cos(3 * phi)
        c = np.column_stack([b * (s1 + 2 * s2), b * (c1 - 2 * c2), self.height - A * s3])
        dc = np.column_stack([b * (c1 + 4 * c2), b * (-s1 + 4 * s2), -3 * A * c3])
        d2c = np.column_stack([b * (-s1 - 8 * s2), b * (-c1 + 8 * c2), 9 * A * s3])
        return c, dc, d2c
