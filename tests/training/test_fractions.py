"""Table I's data fractions: how the pairs are drawn, the gradient-step budget, the hashes."""

from __future__ import annotations

import numpy as np
import pytest
from omegaconf import OmegaConf

from knode_bench.training.build import model_key
from knode_bench.training.data import Trajectory
from knode_bench.training.knode import KNODETraining, epochs_for, fraction_pairs, pairs

pytestmark = pytest.mark.unit

DT = 0.002  # s, the recorded sample interval


def _flight(n: int, traj_id: int = 0) -> Trajectory:
    t = DT * np.arange(n)
    x = np.column_stack([t + traj_id] * 12)  # each sample's time (+ the flight's id)
    return Trajectory(traj_id, "train", 3.0, 1.0, t, x, np.zeros((n, 4)))


def test_strided_takes_every_kth_pair_over_the_whole_flight_keeping_the_time_step():
    flights = [_flight(1601), _flight(801, 100)]
    x, u, y, dt = fraction_pairs(flights, 1 / 16, "strided", 0)
    assert len(x) == 100 + 50 and dt == pytest.approx(DT)
    assert np.allclose(y - x, DT)  # a pair is still one recorded step, never 16
    first = x[:100, 0]
    assert np.allclose(np.diff(first), 16 * DT) and first[-1] > 0.9 * 1600 * DT  # spans it


def test_random_is_seeded_and_prefix_is_the_start():
    flights = [_flight(1601)]
    a = fraction_pairs(flights, 0.25, "random", 3)[0]
    assert len(a) == 400 and np.array_equal(a, fraction_pairs(flights, 0.25, "random", 3)[0])
    assert not np.array_equal(a, fraction_pairs(flights, 0.25, "random", 4)[0])
    assert np.allclose(np.diff(a[:, 0]) > 0, True) and np.allclose(
        fraction_pairs(flights, 0.25, "random", 3)[2] - a, DT)
    p = fraction_pairs(flights, 0.25, "prefix", 0)[0]
    assert p[:, 0].max() < 0.25 * 1600 * DT + DT  # the first quarter only


def test_the_whole_data_is_every_pair_whatever_the_subsample():
    flights = [_flight(101), _flight(51, 7)]
    ref = pairs(flights)
    for how in ("strided", "random", "prefix"):
        got = fraction_pairs(flights, 1.0, how, 0)
        assert all(np.array_equal(a, b) for a, b in zip(got[:3], ref[:3]))
    with pytest.raises(ValueError, match="subsample=thin is invalid; allowed: strided"):
        fraction_pairs(flights, 0.5, "thin", 0)


def test_steps_budget_gives_a_fraction_the_full_datas_gradient_steps():
    cfg = KNODETraining(epochs=100, batch_size=1000, val_every=5)
    assert epochs_for(cfg, 22000, 22000, "steps") == (100, 5)
    assert epochs_for(cfg, 22000, 1375, "epochs") == (100, 5)
    epochs, val = epochs_for(cfg, 22000, 1375, "steps")  # 22 batches against 2 per epoch
    assert (epochs, val) == (1100, 55)
    assert epochs * 2 == 100 * 22  # equal gradient steps
    full = KNODETraining(epochs=10, batch_size=0)
    assert epochs_for(full, 8000, 500, "steps") == (10, 5)  # full batch: one step an epoch
    with pytest.raises(ValueError, match="budget=time is invalid"):
        epochs_for(cfg, 10, 5, "time")


def test_subsample_and_budget_are_in_the_hash_of_a_fraction_only():
    base = {"name": "knode", "seed": 0, "data": {"train": []}}

    def key(**kw):
        return model_key("KNODEModel", OmegaConf.create({**base, **kw}))

    whole = key(data_fraction=1.0)
    assert key(data_fraction=1.0, subsample="prefix", budget="epochs") == whole
    assert key(data_fraction=0.5, subsample="strided", budget="steps") != key(
        data_fraction=0.5, subsample="prefix", budget="steps")
    assert key(data_fraction=0.5, subsample="strided", budget="steps") != key(
        data_fraction=0.5, subsample="strided", budget="epochs")
