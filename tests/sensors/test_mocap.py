"""The mocap's attitude noise is scipy's rotation composition, written out."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from knode_bench.sensors.mocap import _noisy_quat

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("std", [3e-4, 2e-3, 0.3])  # both sides of scipy's 1e-3 rad branch
def test_noisy_quat_equals_scipy(std):
    for i in range(200):
        q = np.random.default_rng(i).normal(size=4)
        got = _noisy_quat(q, std, np.random.default_rng(1000 + i))
        r = np.random.default_rng(1000 + i).normal(0.0, std, 3)
        ref = (Rotation.from_rotvec(r) * Rotation.from_quat(q)).as_quat()
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-15)
