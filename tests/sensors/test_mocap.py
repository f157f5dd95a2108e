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


@pytest.mark.parametrize("order,cutoff_hz,rate_hz", [(2, 12.0, 98.0), (1, 5.0, 98.0),
                                                     (4, 20.0, 98.0)])
def test_filter_step_is_scipys_lfilter_bit_for_bit(order, cutoff_hz, rate_hz, rng):
    from scipy import signal

    from knode_bench.sensors.mocap import filter_step

    b, a = signal.butter(order, cutoff_hz, fs=rate_hz)
    x = 0.3 * rng.normal(size=(500, 3))
    z_ref = z = np.outer(signal.lfilter_zi(b, a), x[0])
    for row in x:
        ref, z_ref = signal.lfilter(b, a, row[None, :], axis=0, zi=z_ref)
        y, z = filter_step(b, a, row, z)
        np.testing.assert_array_equal(y, ref[0])
        np.testing.assert_array_equal(z, z_ref)
