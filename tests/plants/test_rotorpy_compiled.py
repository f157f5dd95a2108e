"""The compiled inner loop is RotorPy's: the same step on random states and set-points, and
the same cascade flight as RotorPy's own controller and ODE."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.plants.base import SetPoint
from knode_bench.plants.rotorpy import RotorPyPlant

pytestmark = pytest.mark.unit


def random_state(rng) -> np.ndarray:
    q = rng.normal(size=4)
    q[3] += 4.0  # within ~20 deg of level
    q = q / np.linalg.norm(q)
    return np.concatenate([rng.normal(size=3), 0.8 * rng.normal(size=3), q, rng.normal(size=3),
                           0.3 * rng.normal(size=3), rng.uniform(1500, 2400, 4)])


@pytest.mark.parametrize("aero", [True, False])
@pytest.mark.parametrize("overrides", [None, {"mass": 0.034, "k_eta": 2.2e-8}],
                         ids=["file", "overrides"])
def test_compiled_step_equals_rotorpys(aero, overrides, rng):
    fast = RotorPyPlant(aero=aero, param_overrides=overrides, kp_pos=(5.0, 6.0, 14.0))
    ref = RotorPyPlant(aero=aero, param_overrides=overrides, kp_pos=(5.0, 6.0, 14.0),
                       engine="rotorpy")
    for _ in range(30):
        s = random_state(rng)
        sp = SetPoint(pos=s[:3] + 0.1 * rng.normal(size=3), vel=rng.normal(size=3),
                      acc=rng.normal(size=3), yaw=float(rng.uniform(-0.3, 0.3)))
        fast._s, ref._s = s.copy(), s.copy()
        fast.step(sp)
        ref.step(sp)
        np.testing.assert_allclose(fast._s, ref._s, rtol=1e-11, atol=1e-11)
        assert fast.t == ref.t


def test_compiled_flight_equals_rotorpys():
    """3 s of set-points along a moving target (1470 periods): the same path to 1e-9 m."""
    plants = {e: RotorPyPlant(engine=e) for e in ("compiled", "rotorpy")}
    paths = {}
    for engine, plant in plants.items():
        plant.reset(np.array([0.5, 0.0, 1.0]))
        pos = []
        for k in range(1470):
            t = k * plant.sample_dt
            target = np.array([0.5 * np.cos(t), 0.5 * np.sin(t), 1.0])
            vel = np.array([-0.5 * np.sin(t), 0.5 * np.cos(t), 0.0])
            plant.step(SetPoint(pos=target, vel=vel, acc=-0.5 * target * np.array([1, 1, 0])))
            pos.append(plant.position)
        paths[engine] = np.array(pos)
    assert np.abs(paths["compiled"] - paths["rotorpy"]).max() <= 1e-9
    assert np.linalg.norm(paths["compiled"][-1] - paths["compiled"][0]) > 0.5  # it flew


@pytest.mark.parametrize("engine", ["compiled", "rotorpy"])
def test_step_periods_are_steps_one_by_one(engine, rng):
    """A frame's inner periods in one call give the numbers of one step at a time, and a
    blow-up stops at the last finite state as a step's RuntimeError does."""
    from knode_bench.plants.base import step_each, step_periods

    a, b = RotorPyPlant(engine=engine), RotorPyPlant(engine=engine)
    for p in (a, b):
        p.reset(np.array([0.0, 0.0, 1.0]))
    for _ in range(3):
        sps = np.zeros((5, 10))
        sps[:, 0:3] = np.array([0.0, 0.0, 1.0]) + 0.05 * rng.normal(size=3)
        sps[:, 6:9] = 0.5 * rng.normal(size=3)
        ta, pa, bad_a = step_periods(a, sps)
        tb, pb, bad_b = step_each(b, sps)
        np.testing.assert_array_equal(ta, tb)
        np.testing.assert_array_equal(pa, pb)
        assert not bad_a and not bad_b and a.t == b.t
        np.testing.assert_array_equal(a._s, b._s)
    if engine == "rotorpy":
        return
    for p in (a, b):
        p._s[10:13] = 1e200  # body rates: the first period overflows
    before, t0 = a._s.copy(), a.t
    ta, pa, bad_a = step_periods(a, sps)
    tb, pb, bad_b = step_each(b, sps)
    assert bad_a and bad_b and len(ta) == len(tb) == 0 and a.t == b.t == t0
    np.testing.assert_array_equal(a._s, before)
    np.testing.assert_array_equal(b._s, before)
