"""State and input references for the MPC from a path reference (differential flatness)."""

from __future__ import annotations

import numpy as np

from knode_bench.physics import layout
from knode_bench.trajectories.base import ReferenceSample


def reference_states(ref: ReferenceSample, gravity: float) -> np.ndarray:
    """Full-state reference (K, 12): position, velocity, drag-free flat attitude, zero rates.

    The attitude is the one whose thrust axis points along acc + g e_z at zero yaw, for the
    Z-X-Y convention (R e_z = [sin th, -cos th sin ph, cos ph cos th] at psi = 0); the body
    rates of the reference are set to zero (their weight in the cost is small).
    """
    k = len(ref.t)
    xr = np.zeros((k, layout.NX))
    xr[:, layout.POS] = ref.pos
    xr[:, layout.VEL] = ref.vel
    z = ref.acc + np.array([0.0, 0.0, gravity])
    z = z / np.linalg.norm(z, axis=1, keepdims=True)
    phi = np.arcsin(np.clip(-z[:, 1], -1.0, 1.0))
    theta = np.arctan2(z[:, 0], z[:, 2])
    xr[:, layout.EULER] = np.column_stack([phi, theta, np.zeros(k)])
    return xr
