"""Physical-experiment analog: RotorPy plant, mocap, cascade MPC, flight logs, recorded plant."""

from __future__ import annotations


import numpy as np
import pandas as pd
import pytest

from knode_bench.evaluation.cascade import fly_cascade
from knode_bench.plants.base import SetPoint
from knode_bench.plants.rotorpy import RotorPyPlant
from knode_bench.records import flight_log as logs
from knode_bench.sensors.mocap import MotionCapture
from knode_bench.training.cascade_data import log_to_samples, lowpass
from knode_bench.control.mpc import MPC
from knode_bench.control.ocp import TranslationalWeights, acceleration_command
from knode_bench.control.solvers import RTISolver
from knode_bench.models.physical import TranslationalModel
from knode_bench.physics.ops import torch_ops
from knode_bench.trajectories import Circle
from tests.conftest import compose_cfg
from tests.helpers import synthetic_log

pytestmark = pytest.mark.integration

TINY_DATA = ["model.data.duration=1.5", "model.data.validation=[{radius:0.75,speed:0.5,duration:1.0}]"]


def cascade_mpc(horizon: int = 10) -> MPC:
    model = TranslationalModel()
    return MPC(model, None, RTISolver(jit=False), horizon=horizon, dt=1 / 98,
               weights=TranslationalWeights(), actuation=acceleration_command(5.0))


# --- physics and plant ------------------------------------------------------------------

def test_translational_model_backends_agree(rng):
    import torch

    model = TranslationalModel()
    x, u = rng.normal(size=(5, 6)), rng.normal(size=(5, 3))
    xd = model.xdot(x, u)
    np.testing.assert_array_equal(xd[:, :3], x[:, 3:])  # rdot = v
    np.testing.assert_array_equal(xd[:, 3:], u)  # vdot = a
    xt = model.xdot(torch.as_tensor(x), torch.as_tensor(u), torch_ops()).numpy()
    f = model.casadi_function()
    xc = np.array([np.array(f(x[i], u[i])).ravel() for i in range(5)])
    np.testing.assert_allclose(xt, xd, atol=1e-15)
    np.testing.assert_allclose(xc, xd, atol=1e-15)


def test_rk4_over_rotorpy_matches_rotorpys_own_step():
    """Our fixed-step RK4 of RotorPy's ODE equals RotorPy's solve_ivp step (same command)."""
    plant = RotorPyPlant()
    plant.reset(np.array([0.0, 0.0, 1.0]))
    sp = SetPoint(pos=np.array([0.05, -0.03, 1.02]), vel=np.zeros(3), acc=np.array([0.3, 0.0, 0.1]))
    state = plant.state
    for _ in range(150):  # 0.3 s of the inner loop
        cmd = plant.motor_command(sp)
        state = plant.vehicle.step(state, {"cmd_motor_speeds": cmd}, plant.sample_dt)
        plant.step(sp)
        np.testing.assert_allclose(plant.position, state["x"], atol=2e-6)
        np.testing.assert_allclose(plant.velocity, state["v"], atol=2e-5)
    assert np.linalg.norm(plant.position - np.array([0, 0, 1.0])) > 2e-3  # it moved


def test_rotorpy_plant_hovers_and_reports_its_aerodynamics():
    plant = RotorPyPlant()
    plant.reset(np.array([0.2, 0.1, 1.0]))
    hover = SetPoint(pos=np.array([0.2, 0.1, 1.0]), vel=np.zeros(3), acc=np.zeros(3))
    for _ in range(245):
        plant.step(hover)
    assert np.linalg.norm(plant.position - hover.pos) < 1e-3
    info = plant.describe()
    assert info["aero"] and info["k_d"] > 0 and info["k_z"] > 0


def test_marker_mass_is_the_vehicles_not_the_controllers():
    plant = RotorPyPlant(param_overrides={"mass": 0.032})
    assert plant.vehicle.mass == 0.032 and plant.controller.mass == 0.03
    with pytest.raises(ValueError, match=r"plant.param_overrides=\[.mas.\] is invalid; allowed: keys of RotorPy.s quad_params"):
        RotorPyPlant(param_overrides={"mas": 0.032})


# --- motion capture -----------------------------------------------------------------------

def test_mocap_delays_by_its_latency_and_estimates_velocity():
    mocap = MotionCapture(pos_noise_std=0.0, att_noise_std=0.0, latency_frames=2,
                          vel_cutoff_hz=None)
    mocap.reset(np.random.default_rng(0))
    v = np.array([0.5, -0.2, 0.0])
    frames = [mocap.capture(k * mocap.period, v * k * mocap.period, np.array([0, 0, 0, 1.0]))
              for k in range(6)]
    assert frames[0] is None and frames[1] is None
    assert frames[2].t_capture == 0.0 and frames[5].t_capture == pytest.approx(3 * mocap.period)
    np.testing.assert_allclose(frames[5].vel, v, atol=1e-12)


def test_mocap_noise_has_its_std_and_follows_the_seed():
    def noise(seed):
        m = MotionCapture(pos_noise_std=1e-3, latency_frames=0)
        m.reset(np.random.default_rng(seed))
        return np.array([m.capture(0.0, np.zeros(3), np.array([0, 0, 0, 1.0])).pos
                         for _ in range(4000)])
    a, b = noise(3), noise(3)
    np.testing.assert_array_equal(a, b)
    assert np.std(a) == pytest.approx(1e-3, rel=0.05)
    assert not np.array_equal(a, noise(4))


# --- MPC on the translational model -----------------------------------------------------

def test_cascade_mpc_on_the_reference_commands_its_acceleration():
    """Golden value: on the reference, the command is the path's acceleration."""
    mpc = cascade_mpc()
    ref = Circle(0.5, 0.5, ramp_time=0.0)
    t = mpc.dt * np.arange(mpc.horizon + 1)
    s = ref.sample(t)
    xref = np.hstack([s.pos, s.vel])
    mpc.reset(xref[0], xref)
    for _ in range(3):
        step = mpc.step(xref[0], xref, s.acc[:-1])
    assert step.success
    np.testing.assert_allclose(step.u, s.acc[0], atol=2e-3)


def test_cascade_flight_tracks_and_is_seed_deterministic():
    def flight(seed):
        return fly_cascade(RotorPyPlant(), MotionCapture(), cascade_mpc(20),
                           Circle(0.5, 0.5), 1.0, np.random.default_rng(seed))
    a, b = flight(7), flight(7)
    assert not a.diverged and len(a.log) == 98
    err = np.linalg.norm(a.pos_dense - a.pos_ref_dense, axis=1)
    assert err.max() < 0.02  # m
    pd.testing.assert_frame_equal(a.log.drop(columns="solve_time_ms"),
                                  b.log.drop(columns="solve_time_ms"))
    logs.validate_log(a.log, "flight")  # a flight is a schema-valid log


def test_lab_flights_vary_with_the_seed_and_repeat_with_it():
    """In the calibrated lab two run seeds fly differently (battery, gust, noise) and the same
    seed flies the same numbers; mean conditions ignore the seed's draws of the lab."""
    from knode_bench.plants.lab import Lab

    lab = Lab(motor_spread=0.02, trim_deg=(1.0, -1.0), battery_thrust=(0.92, 0.98),
              gust_amplitude=(0.0, 0.2), motor_noise_std=2.0, radio_delay_s=0.01,
              radio_jitter_s=0.008, onboard_estimate=True, name="test")

    def flight(seed, mean=False):
        plant = RotorPyPlant(lab=lab)
        f = fly_cascade(plant, MotionCapture(), cascade_mpc(20), Circle(0.5, 0.5), 1.0,
                        np.random.default_rng(seed), mean_conditions=mean)
        return f, plant.run

    (a, ra), (b, rb), (c, rc) = flight(3), flight(3), flight(4)
    np.testing.assert_array_equal(a.pos_dense, b.pos_dense)
    assert ra.thrust0 == rb.thrust0 and ra.thrust0 != rc.thrust0
    assert ra.gust_phase != rc.gust_phase
    assert np.abs(a.pos_dense - c.pos_dense).max() > 1e-4  # m
    (m1, r1), (m2, _) = flight(3, mean=True), flight(4, mean=True)
    assert r1.thrust0 == pytest.approx(0.95) and r1.gust_amplitude == 0.0
    # only the mocap noise differs between the two mean-condition flights
    assert np.abs(m1.pos_dense - m2.pos_dense).max() < np.abs(a.pos_dense - c.pos_dense).max()


# --- flight logs ----------------------------------------------------------------------------

BAD_LOGS = [
    (lambda d: d.drop(columns=["qw"]), "missing column(s) qw"),
    (lambda d: d.assign(x=d.x.where(d.index != 5)), "column x has 1 NaN/inf value(s), first at row 5"),
    (lambda d: d.assign(t=d.t.where(d.index != 7, d.t[6])), "column t is not strictly increasing (duplicated at row 7"),
    (lambda d: d.assign(t=d.t[::-1].to_numpy()), "column t is not strictly increasing (decreasing"),
    (lambda d: d.assign(t=d.t * 1000), "column t steps by 10.2041 per row (median); expected seconds"),
    (lambda d: d.assign(x=d.x * 1000), "column x reaches 500; expected m (millimetres?)"),
    (lambda d: d.assign(qw=90.0), "are not a unit quaternion"),
    (lambda d: d.assign(ax_cmd=d.ax_cmd.astype(str)), "column ax_cmd is not numeric"),
    (lambda d: d.assign(p=100.0), "column p reaches 100; expected rad/s (deg/s?)"),
]


@pytest.mark.parametrize("edit,expected", BAD_LOGS)
def test_bad_log_is_one_clear_error(edit, expected, tmp_path):
    path = tmp_path / "flight.parquet"
    edit(synthetic_log()).to_parquet(path)
    with pytest.raises(logs.FlightLogError) as exc:
        logs.read_log(path)
    msg = str(exc.value)
    assert len(msg.splitlines()) == 1 and str(path) in msg and expected in msg


def test_log_samples_filter_velocity_and_align_latency():
    log = synthetic_log(600)
    rng = np.random.default_rng(0)
    noisy = log.assign(x=log.x + rng.normal(0, 3e-4, len(log)), y=log.y + rng.normal(0, 3e-4, len(log)))
    s = log_to_samples(noisy, "from_positions", 5.0, 5, "synthetic", latency_frames=1)
    assert len(s) == len(log) - 1
    np.testing.assert_array_equal(s.ax.to_numpy(), log.ax_cmd.to_numpy()[:-1])
    np.testing.assert_array_equal(s.x.to_numpy(), noisy.x.to_numpy()[1:])
    w = 1.0
    true_vx = -0.5 * np.sin(w * log.t.to_numpy()[1:])
    inner = slice(50, -50)  # away from the filter's edges
    assert np.abs(s.vx.to_numpy()[inner] - true_vx[inner]).max() < 0.01
    raw = np.gradient(noisy.x.to_numpy(), log.t.to_numpy())[1:]
    assert np.std(raw[inner] - true_vx[inner]) > 5 * np.std(s.vx.to_numpy()[inner] - true_vx[inner])
    with pytest.raises(ValueError, match="data.filter.cutoff_hz must be in"):
        lowpass(np.zeros((10, 3)), 98.0, 60.0)


# --- tasks end to end ---------------------------------------------------------------------

def test_cascade_task_end_to_end(tmp_path):
    from knode_bench.experiments.cascade import run_cascade

    cfg = compose_cfg("cascade", ["duration=0.5", "mpc.horizon=10", f"output_dir={tmp_path}",
                                  "progress=false", "scenario=small_circle"])
    res = run_cascade(cfg)
    log = logs.read_log(tmp_path / "flight_log.parquet")
    assert len(log) == 49 and {"true_x", "ref_x", "solve_time_ms"} <= set(log.columns)
    m = pd.read_parquet(tmp_path / "metrics.parquet")
    assert set(m.scenario) == {"small_circle"} and (m.radius == 0.3).all()
    assert res["metrics"]["dtw_planar"] > 0 and (tmp_path / "run.rrd").exists()
    assert (tmp_path / "provenance.json").exists()


def test_cascade_task_with_a_learned_model_records_where_it_may_be_trusted(tmp_path,
                                                                          monkeypatch):
    """A learned model's run records its residual fit on the flown states and their
    distance to its training data (residual_fit), and the lab's drawn run conditions."""
    from knode_bench.experiments.cascade import run_cascade

    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    cfg = compose_cfg("cascade", ["duration=1.0", "mpc.horizon=10", f"output_dir={tmp_path}",
                                  "progress=false", "model=cf_knode", "model.training.epochs=2",
                                  "mpc.solver.jit=false", *TINY_DATA])
    m = run_cascade(cfg)["metrics"]
    assert m["residual_rmse"] > 0 and m["nominal_residual_rmse"] > 0
    assert m["coverage_distance"] >= 0 and 0 <= m["uncovered_share"] <= 1
    assert 0.92 <= m["lab_thrust0"] <= 0.98


def test_recorded_plant_trains_and_predicts_from_logs(tmp_path, monkeypatch):
    """Logs recorded from plant=rotorpy_se3 in the calibrated lab (its default) go through
    plant=recorded: data, training, open loop; the log carries the base station's view (mocap
    pose, commands) beside the simulator's truth (true_* columns), and only the former is read."""
    from knode_bench.experiments.common import build
    from knode_bench.experiments.cascade import run_cascade_open_loop

    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    paths = {}
    lab_cfg = compose_cfg("cascade", [])
    assert lab_cfg.plant.lab.name == "crazyflie"
    for name, radius, seed in (("train", 0.5, 0), ("val", 0.75, 1), ("test", 0.3, 2)):
        flight = fly_cascade(build(lab_cfg, "plant"), MotionCapture(), cascade_mpc(20),
                             Circle(radius, 0.5), 1.5, np.random.default_rng(seed))
        assert {*logs.REQUIRED, "true_x", "true_vx"} <= set(flight.log.columns)
        # the pose the base station saw is not the truth (mocap noise and latency, the lab)
        assert np.abs(flight.log["x"] - flight.log["true_x"]).max() > 0
        paths[name] = logs.write_log(flight.log, tmp_path / f"{name}.parquet")
    flights = ",".join(f"{{path:{p},split:{s}}}" for s, p in paths.items())
    over = ["plant=recorded", f"plant.flights=[{flights}]", "model=cf_knode",
            "model.training.epochs=3", f"output_dir={tmp_path / 'out'}", "progress=false"]
    cfg = compose_cfg("cascade_open_loop", over)
    model = build(cfg, "model")
    assert model.layout.state == ("x", "y", "z", "vx", "vy", "vz") and model.name == "knode"
    res = run_cascade_open_loop(cfg)
    table = res["metrics"]
    assert set(table.model) == {"nominal", "knode"} and set(table.plant) == {"recorded"}
    assert table["log"].str.startswith("test").all()
    # a missing log is named before any work
    bad = compose_cfg("cascade_open_loop", ["plant=recorded",
                                            f"plant.flights=[{{path:{tmp_path}/nope.parquet,split:test}}]"])
    from knode_bench.config.validation import ConfigError, validate

    with pytest.raises(ConfigError, match=r"plant.flights\[0\].path=.*nope.parquet is invalid; allowed: an existing flight log"):
        validate(bad)


def test_model_file_for_another_layout_fails_clearly(tmp_path):
    from knode_bench.models.io import ModelFileError, load_model, save_model
    from knode_bench.models.residual import KNODEModel, ResidualSpec
    from knode_bench.physics.params import VehicleParams

    spec = ResidualSpec(("vx", "vy", "vz"), ("vx", "vy", "vz"), np.zeros(3), np.ones(3),
                        np.ones(3))
    layers = [(np.zeros((4, 3)), np.zeros(4)), (np.zeros((3, 4)), np.zeros(3))]
    v = VehicleParams()
    save_model(KNODEModel(v, spec, layers), tmp_path / "m", {})  # the 12-D quadrotor layout
    with pytest.raises(ModelFileError, match=r"was made for state layout .*\(model.base: TranslationalModel\)"):
        load_model(tmp_path / "m", v, base=TranslationalModel(v))


def test_closed_loop_refuses_a_recorded_plant(tmp_path):
    from knode_bench.config.validation import ConfigError, validate

    paths = []
    for i in range(2):
        paths.append(tmp_path / f"{i}.parquet")
        synthetic_log().to_parquet(paths[-1])
    cfg = compose_cfg("cascade", ["plant=recorded", f"plant.flights=[{{path:{paths[0]},split:test}}]",
                                  f"output_dir={tmp_path / 'o'}"])
    with pytest.raises(ConfigError, match="plant=recorded is invalid for tasks.cascade; allowed: "
                                          "rotorpy_se3"):
        validate(cfg)


BAD_CASCADE = [
    (["scenario=foo"], "scenario=foo is not an option; allowed: large_circle, slow_circle, "
                       "small_circle, training_circle"),
    (["plant=recorded"], "plant=recorded is invalid for tasks.cascade; allowed: rotorpy_se3"),
    (["plant.inner_rate_hz=500"], "plant.inner_rate_hz=500.0 is invalid; allowed: a multiple of "
                                  "mocap.rate_hz=98.0"),
    (["mpc.dt=0.02"], "mpc.dt=0.02 is invalid; allowed: 1/mocap.rate_hz"),
    (["mocap.latency_frames=-1"], "mocap.latency_frames=-1 is invalid; allowed: an integer >= 0"),
    (["-m", "seed=0,1", "speed=0"], "speed=0.0 is invalid"),
]


@pytest.mark.parametrize("argv,expected", BAD_CASCADE)
def test_bad_cascade_input_is_one_line(argv, expected, capsys):
    from knode_bench.config.cli import preflight

    with pytest.raises(SystemExit) as exc:
        preflight("cascade", argv)
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and len(err.splitlines()) == 1 and expected in err


def test_edited_log_is_not_served_from_the_dataset_cache(tmp_path):
    from knode_bench.training.data import dataset_key

    path = tmp_path / "a.parquet"
    synthetic_log().to_parquet(path)
    over = ["plant=recorded", f"plant.flights=[{{path:{path},split:train}}]", "model=cf_knode"]
    key = dataset_key(compose_cfg("cascade", over).model.data)
    synthetic_log(radius=0.6).to_parquet(path)
    assert dataset_key(compose_cfg("cascade", over).model.data) != key


def test_generate_data_task_accepts_recorded_logs(tmp_path, monkeypatch):
    import json

    from knode_bench.experiments.generate_data import run_generate_data

    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    for name, radius in (("a", 0.5), ("b", 1.0)):
        synthetic_log(radius=radius).to_parquet(tmp_path / f"{name}.parquet")
    flights = (f"[{{path:{tmp_path / 'a.parquet'},split:train,radius:0.5,speed:0.5}},"
               f"{{path:{tmp_path / 'b.parquet'},split:val}}]")
    cfg = compose_cfg("generate_data", ["data=crazyflie", "plant=recorded",
                                        f"plant.flights={flights}", f"output_dir={tmp_path / 'o'}"])
    ds = run_generate_data(cfg)["dataset"]
    meta = json.loads((tmp_path / "o" / "data.json").read_text())
    assert meta["layout"]["inputs"] == ["ax", "ay", "az"] and ds.layout.nx == 6
    assert set(ds.frame.split) == {"train", "val"} and (ds.frame[ds.frame.split == "train"].radius == 0.5).all()
    assert len(ds.trajectories("train")[0].t) == 299  # one frame of latency alignment
