"""The multi-step protocol on synthetic logs with known answers, and its bootstrap."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from knode_bench.evaluation import multistep as ms
from knode_bench.models.multistep import HoldPredictor, RigidBodyPredictor
from knode_bench.physics.quaternion import rotor_wrench
from tests.plants.test_nanodrone import brushless

pytestmark = pytest.mark.unit


def constant_velocity_log(n=400, speed=1.5, dt=0.01) -> pd.DataFrame:
    """A level flight at constant velocity along x with the rotors at hover."""
    v = brushless()
    hover = np.sqrt(v.mass * v.gravity / (4 * v.k_thrust))
    t = np.arange(n) * dt
    frame = pd.DataFrame({"t": t, "x": speed * t, "y": 0.0, "z": 0.5, "vx": speed, "vy": 0.0,
                          "vz": 0.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0,
                          "p": 0.0, "q": 0.0, "r": 0.0})
    for i in range(4):
        frame[f"omega{i + 1}"] = hover
    return frame


def test_hold_errors_are_the_distance_flown():
    log = constant_velocity_log()
    err = ms.flight_errors(HoldPredictor(), log, horizon=50)
    h = np.arange(1, 51)
    assert err["position"].shape == (400 - 50, 50)
    assert np.allclose(err["position"], 1.5 * 0.01 * h[None, :], atol=1e-12)
    assert np.allclose(err["velocity"], 0) and np.allclose(err["rotation"], 0)


def test_physics_predicts_a_level_hover_flight_exactly():
    err = ms.flight_errors(RigidBodyPredictor(brushless()), constant_velocity_log(), horizon=20)
    assert max(float(e.max()) for e in err.values()) < 1e-9


def test_repeated_rows_never_start_a_rollout():
    log = constant_velocity_log()
    log["state_repeat"] = False
    log.loc[[10, 11, 200], "state_repeat"] = True
    starts = ms.valid_starts(len(log), 50, log["state_repeat"].to_numpy())
    assert not {10, 11, 200} & set(starts) and len(starts) == 350 - 3


def test_geodesic_angle():
    a = np.array([0.0, 0.0, 0.0, 1.0])
    b = np.array([np.sin(0.3), 0.0, 0.0, np.cos(0.3)])
    assert np.isclose(ms.geodesic(a, b), 0.6) and np.isclose(ms.geodesic(a, -a), 0.0)


def test_block_bootstrap_brackets_the_estimate_and_follows_its_seed():
    rng = np.random.default_rng(3)
    per = {f"f{i}": {m: rng.gamma(2.0, 1.0 + i, size=(300, 50)) for m in ms.ERRORS}
           for i in range(4)}
    a = ms.block_bootstrap(per, [1, 10, 50], 300, np.random.default_rng(0))
    b = ms.block_bootstrap(per, [1, 10, 50], 300, np.random.default_rng(0))
    pd.testing.assert_frame_equal(a, b)
    assert len(a) == 4 * 4 and set(a.horizon) == {1, 10, 50, -1}
    assert np.all(a.lo <= a.estimate) and np.all(a.estimate <= a.hi) and np.all(a.lo < a.hi)
    pooled = np.concatenate([per[f]["position"] for f in per])
    row = a[(a.metric == "mae_position") & (a.horizon == 10)].iloc[0]
    assert np.isclose(row.estimate, pooled[:, 9].mean())


def test_mixer_inputs_drive_the_prediction():
    """A roll torque from the rotor speeds turns the predicted attitude."""
    v = brushless()
    log = constant_velocity_log(n=120)
    log["omega3"] *= 1.05
    log["omega4"] *= 1.05  # rotors 3 and 4 (left) faster: positive roll torque
    assert rotor_wrench(log[["omega1", "omega2", "omega3", "omega4"]].to_numpy()[:1], v)[0, 1] > 0
    err = ms.flight_errors(RigidBodyPredictor(v), log, horizon=20)
    assert err["body_rate"][:, -1].min() > 0.1


@pytest.mark.integration
def test_a_simulated_flight_follows_the_same_protocol(tmp_path, monkeypatch):
    """plant=sim_drag: one nominal-MPC flight logged at 100 Hz; the physics row predicts
    its attitude and body rates exactly (the simulator's rigid body is the nominal one) and
    its position up to the drag it lacks; hold is worse."""
    from knode_bench.experiments.multistep import run_multistep
    from tests.conftest import compose_cfg

    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    out = {}
    for model in ("hold", "physics"):
        cfg = compose_cfg("multistep", ["plant=sim_drag", f"model={model}", "duration=3.0",
                                        "bootstrap=20", f"output_dir={tmp_path / model}",
                                        "progress=false"])
        iv = run_multistep(cfg)["intervals"].set_index(["metric", "horizon"])["estimate"]
        out[model] = iv
    assert out["physics"][("mae_rotation", 50)] < 1e-6
    assert out["physics"][("mae_body_rate", 50)] < 1e-6
    assert out["physics"][("mae_position", 50)] < out["hold"][("mae_position", 50)]
