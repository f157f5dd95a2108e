"""Online KNODE (training/online.py): the learner on a flight's samples, and the task."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from knode_bench import codegen
from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.experiments.closed_loop import run_closed_loop
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants.base import PlantSegment
from knode_bench.plants.events import EventPlant, Payload
from knode_bench.plants.sim import SimulatedPlant
from knode_bench.trajectories import Circle
from knode_bench.training.online import OnlineKNODEModel, OnlineLearner, OnlineSettings, zeroed
from tests.conftest import compose_cfg
from tests.models.test_mlp_kernel import knode

SMALL = OnlineSettings(period=0.1, window=0.2, stride=2, steps=3, lr=1e-3, delay=0.1)


def online(rng, settings=SMALL) -> OnlineKNODEModel:
    base = knode(rng, hidden=(16, 8))  # small: its kernel compiles in seconds
    return OnlineKNODEModel(base.vehicle, base.spec, base.layers, base.act, "knode_online",
                            online=settings)


def flight(model, duration=0.4, event=None):
    v = VehicleParams()
    plant = SimulatedPlant(v, DragParams())
    plant = EventPlant(plant, event) if event is not None else plant
    adapter = model.adapter(plant.sample_dt)
    return fly(plant, MPC(model, v, RTISolver()), Circle(4.0, 1.0), duration,
               adapter=adapter), adapter


@pytest.mark.integration
def test_learner_is_deterministic_and_waits_its_delay(rng):
    model = online(rng)
    (a, la), (b, lb) = flight(model), flight(model)
    np.testing.assert_array_equal(a.u, b.u)
    assert [r["loss_after"] for r in la.log] == [r["loss_after"] for r in lb.log]
    assert len(la.log) == 4  # updates at 0.1, 0.2, 0.3, 0.4 s
    for row in la.log:
        assert row["usable_at"] == pytest.approx(row["t"] + SMALL.delay)
        assert row["loss_after"] < row["loss_before"]  # each update fits its window better
    # the first update's weights fly from 0.2 s on: before, the flight is the offline one's
    (offline, _) = flight(OnlineKNODEModel(model.vehicle, model.spec, model.layers, model.act,
                                           online=OnlineSettings(period=10.0)))
    k = int(round(0.2 / 0.05))
    np.testing.assert_array_equal(a.u[:k], offline.u[:k])
    assert not np.allclose(a.u[k:], offline.u[k:])


@pytest.mark.integration
def test_weight_swaps_reuse_the_compiled_step(rng):
    model = online(rng)
    flight(model, duration=0.1)  # builds the step
    before = set(codegen.cache_dir().glob("*.so"))
    _, learner = flight(model, duration=0.4, event=Payload(time=0.2))
    assert len(learner.log) == 4 and set(codegen.cache_dir().glob("*.so")) == before


@pytest.mark.unit
def test_window_and_parameters_at(rng):
    model = online(rng)
    learner = OnlineLearner(model, OnlineSettings(period=100.0, window=0.1), 0.002)
    x = np.zeros((26, 12))
    for k in range(6):  # six 0.05 s intervals: the window keeps the last 0.1 s (2 intervals)
        seg = PlantSegment(t=0.05 * k + 0.002 * np.arange(1, 26), x=x[1:])
        learner.observe(0.05 * k, x[0], np.ones(4), seg)
    xs, us, ys = learner._pairs()
    assert len(learner._t) == 2 and len(xs) == 2 * 25 // 5
    assert learner.parameters_at(10.0) is None  # no update yet
    learner.pending = [(0.5, np.ones(3)), (1.0, 2 * np.ones(3))]
    assert learner.parameters_at(0.4) is None
    np.testing.assert_array_equal(learner.parameters_at(1.2), 2 * np.ones(3))
    assert learner.pending == []


@pytest.mark.unit
def test_zero_start_has_no_residual(rng):
    model = online(rng)
    flat = OnlineKNODEModel(model.vehicle, model.spec, zeroed(model), model.act)
    x, u = np.zeros((4, 12)), np.tile(model.vehicle.hover_input, (4, 1))
    x[:, 3] = [0.1, 0.5, 1.0, 2.0]
    np.testing.assert_array_equal(flat.xdot(x, u), model.base.xdot(x, u))


@pytest.mark.integration
def test_task_with_an_online_model_and_an_event(tmp_path):
    cfg = compose_cfg(overrides=[f"output_dir={tmp_path}", "progress=false", "rrd=false",
                                 "model=knode_online", "+train_epochs=1",
                                 "model.offline.architecture.hidden=[8]",
                                 "model.offline.data.flights=1", "model.offline.data.duration=4.0",
                                 "model.online.period=0.25", "model.online.delay=0.25",
                                 "model.online.window=0.5", "model.online.steps=2",
                                 "event=payload", "event.time=0.5", "duration=1.0"])
    res = run_closed_loop(cfg)
    updates = pd.read_parquet(tmp_path / "updates.parquet")
    assert len(updates) == 4 and (updates["seed"] == 0).all()
    m = res["metrics"]
    assert m["online_updates"] == 4 and np.isfinite(m["update_ms_median"])
    assert {"pre_rmse", "post_rmse", "recovery_s", "recovered", "event_time"} <= set(m)
    assert m["event_time"] == 0.5
