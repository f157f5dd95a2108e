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


@pytest.mark.unit
def test_floored_outputs_keep_the_function(rng):
    from dataclasses import replace

    from knode_bench.training.online import OUTPUT_FLOORS, floored_outputs

    model = online(rng)
    tiny = replace(model.spec, out_scale=np.full(len(model.spec.outputs), 1e-3))
    before = OnlineKNODEModel(model.vehicle, tiny, model.layers, model.act)
    spec, layers = floored_outputs(tiny, model.layers)
    after = OnlineKNODEModel(model.vehicle, spec, layers, model.act)
    assert list(spec.out_scale) == [OUTPUT_FLOORS[n] for n in spec.outputs]
    x = rng.normal(size=(16, 12)) * 0.3
    u = np.tile(model.vehicle.hover_input, (16, 1))
    np.testing.assert_allclose(after.xdot(x, u), before.xdot(x, u), rtol=1e-12, atol=1e-12)


def _hover_residual(model, layers):
    m = OnlineKNODEModel(model.vehicle, model.spec, layers, model.act)
    return np.stack(m.residual(np.zeros(12), model.vehicle.hover_input), axis=-1)


@pytest.mark.integration
@pytest.mark.parametrize("rule", ["derivative", "rk4"])
def test_each_rule_learns_a_payload(rng, rule):
    """From no residual, 0.8 s of updates on a plant carrying the payload from 0.05 s move
    the residual's vz at hover to the payload's: the thrust T over the heavier vehicle less
    T / m, -T dm / (m (m + dm)), between -g dm / (m + dm) (T = m g) and -g dm / m (T holding
    the heavier vehicle)."""
    from knode_bench.training.online import floored_outputs

    base = online(rng)
    spec, layers = floored_outputs(base.spec, zeroed(base))
    settings = OnlineSettings(period=0.1, window=0.2, stride=2, steps=30, delay=0.0, rule=rule)
    model = OnlineKNODEModel(base.vehicle, spec, layers, base.act, online=settings)
    payload = Payload(time=0.05)
    _, learner = flight(model, duration=0.85, event=payload)
    v = model.vehicle
    light, heavy = (-9.81 * payload.mass / (v.mass + payload.mass),
                    -9.81 * payload.mass / v.mass)  # m/s^2
    learned = learner.model.__class__(v, spec, [(W.detach().numpy(), b.detach().numpy())
                                                for W, b in zip(learner.params[::2],
                                                                learner.params[1::2])], base.act)
    vz = _hover_residual(learned, learned.layers)[spec.outputs.index("vz")]
    assert 1.1 * heavy < vz < 0.5 * light  # more than half of the way, not past it


@pytest.mark.unit
def test_last_layer_only_and_the_anchor(rng):
    model = online(rng)
    x = np.cumsum(rng.normal(size=(26, 12)) * 1e-3, axis=0)
    seg = PlantSegment(t=0.002 * np.arange(1, 26), x=x[1:])

    def fitted(**kw):
        learner = OnlineLearner(model, OnlineSettings(period=0.05, window=1.0, stride=1,
                                                      steps=20, lr=1e-2, **kw), 0.002)
        learner.observe(0.0, x[0], model.vehicle.hover_input, seg)
        assert len(learner.log) == 1
        return [p.detach().numpy() for p in learner.params]

    start = [np.asarray(a, float) for wb in model.layers for a in wb]
    last = fitted(layers="last", anchor=0.0)
    for p, p0 in zip(last[:-2], start[:-2]):
        np.testing.assert_array_equal(p, p0)  # the hidden layers stay
    assert not np.array_equal(last[-1], start[-1])
    free, pulled = fitted(anchor=0.0), fitted(anchor=1e4)
    dist = [sum(float(np.sum((p - p0) ** 2)) for p, p0 in zip(ps[:-1], start[:-1]))
            for ps in (free, pulled)]
    assert dist[1] < 0.5 * dist[0]
