"""The out-of-envelope share: samples inside the training data count 0, samples beyond it 1;
a training sample's own flight next to it in time is not its neighbour."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.evaluation.envelope import (FLOOR, fit_envelope, kinematics,
                                             outside_fraction)

pytestmark = pytest.mark.unit


def _circle_flight(radius: float, speed: float, duration: float, dt: float = 0.002):
    """t (K,), velocity (K, 3) of a planar circle flown at constant speed."""
    t = np.arange(0.0, duration, dt)
    w = speed / radius
    vel = speed * np.column_stack([-np.sin(w * t), np.cos(w * t), np.zeros_like(t)])
    return t, vel


def _envelope(*flights):
    parts = [kinematics(*f) for f in flights]
    return fit_envelope(np.vstack([p[0] for p in parts]),
                        np.concatenate([np.full(len(p[1]), k) for k, p in enumerate(parts)]),
                        np.concatenate([p[1] for p in parts]))


def test_kinematics_differentiates_and_thins():
    t, vel = _circle_flight(2.0, 1.0, 10.0)
    samples, times = kinematics(t, vel)
    assert samples.shape == (200, 6) and np.allclose(np.diff(times), 0.05)
    acc = np.linalg.norm(samples[1:-1, 3:], axis=1)
    np.testing.assert_allclose(acc, 1.0**2 / 2.0, rtol=1e-5)  # v^2 / r, m/s^2


def test_inside_the_data_is_interpolation_and_beyond_it_extrapolation():
    env = _envelope(_circle_flight(2.0, 1.0, 14.0), _circle_flight(3.0, 1.5, 14.0))
    inside, _ = kinematics(*_circle_flight(2.0, 1.0, 20.0))  # a training circle, re-flown
    assert outside_fraction(env, inside) == 0.0
    t, vel = _circle_flight(3.0, 1.0, 20.0)
    climb = vel + np.array([0.0, 0.0, 0.5])  # the same circle climbing at 0.5 m/s
    assert outside_fraction(env, kinematics(t, climb)[0]) == 1.0
    assert np.isnan(outside_fraction(env, np.empty((0, 6))))


def test_a_dense_flight_does_not_make_its_own_neighbour():
    """One training lap: with the next sample as neighbour, the threshold would be the
    sampling step and a slightly slower lap would count as outside; the own flight within
    1 s is excluded, so the threshold is the distance across the data."""
    env = _envelope(_circle_flight(2.0, 1.0, 14.0))
    step = 0.05 * 1.0 / 2.0 * 1.0 / env.scale[0]  # one sample's velocity change, scaled
    assert env.threshold > 10 * step
    slower, _ = kinematics(*_circle_flight(2.0, 0.97, 20.0))
    assert outside_fraction(env, slower) == 0.0


def test_a_component_the_data_never_moved_in_is_scaled_by_the_floor():
    env = _envelope(_circle_flight(2.0, 1.0, 14.0))
    assert env.scale[2] == FLOOR and env.scale[5] == FLOOR  # v_z, a_z: no spread in the data
    with pytest.raises(ValueError, match="need"):
        fit_envelope(np.zeros((5, 4)), np.zeros(5), np.arange(5.0))


@pytest.mark.unit
def test_histogram_frame_counts_every_sample_once_in_fixed_bins():
    from knode_bench.evaluation.envelope import HIST_EDGES, histogram_frame

    samples = np.array([[0.1, -0.1, 0.0, 3.0, 4.0, 0.0],  # |a| = 5: the last bin's edge
                        [5.0, 0.1, -0.05, 0.0, 0.0, 0.1]])  # vx beyond the edges: end bin
    frame = histogram_frame(samples)
    assert set(frame.variable) == set(HIST_EDGES)
    np.testing.assert_allclose(frame.groupby("variable").share.sum(), 1.0)
    vx = frame[frame.variable == "vx"]
    assert vx[(vx.lo <= 0.1) & (vx.hi > 0.1)].share.item() == 0.5
    assert vx.iloc[-1].share == 0.5
    acc = frame[frame.variable == "acc"]
    assert acc.iloc[-1].share == 0.5 and acc.iloc[0].share == 0.5
