"""References: analytic derivatives match finite differences; commanded speed; smooth start."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.trajectories import Circle, Lemniscate
from tests.helpers import check_reference

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("cls", [Circle, Lemniscate])
@pytest.mark.parametrize("radius,speed", [(2.0, 0.5), (5.0, 1.25), (7.0, 1.75)])
def test_derivatives_and_speed(cls, radius, speed):
    ref = cls(radius, speed, height=1.5, phase=0.4)
    _, s = check_reference(ref, speed, vel_tol=1e-4 * max(1.0, speed**2 / radius) * 10)
    assert np.all(s.pos[:, 2] == 1.5)


@pytest.mark.parametrize("cls", [Circle, Lemniscate])
def test_smooth_start_from_hover(cls):
    ref = cls(4.0, 1.0, ramp_time=2.0)
    s = ref.sample(np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_allclose(s.vel[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(s.acc[0], 0.0, atol=1e-12)
    assert np.linalg.norm(s.vel[1]) == pytest.approx(0.5)
    assert np.linalg.norm(s.vel[2]) == pytest.approx(1.0)


def test_shapes_and_phase():
    c = Circle(3.0, 1.0, phase=np.pi / 2)
    np.testing.assert_allclose(c.sample(np.array([0.0])).pos[0], [0.0, 3.0, 1.0], atol=1e-12)
    lem = Lemniscate(5.0, 1.0)
    p = lem.sample(np.linspace(0, lem.lap_length + 2, 5000)).pos
    assert p[:, 0].max() == pytest.approx(5.0, abs=1e-3)
    assert p[:, 1].max() == pytest.approx(2.5, abs=1e-3)


@pytest.mark.parametrize("kwargs,key", [({"radius": -1, "speed": 1}, "radius"),
                                        ({"radius": 2, "speed": 0}, "speed")])
def test_bad_parameters(kwargs, key):
    with pytest.raises(ValueError, match=key):
        Circle(**kwargs)
