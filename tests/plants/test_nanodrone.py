"""The real-flights importer against a synthetic raw log with known answers: a flight the
tests write in the raw format from the quaternion physics, with a known motor lag, spikes,
missing samples and repeated rows (no real data involved)."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from knode_bench.physics.params import VehicleParams
from knode_bench.physics.quaternion import quat_xdot, rotor_wrench
from knode_bench.plants import nanodrone as nd
from knode_bench.plants.nanodrone_plant import resolve_splits
from knode_bench.records.flight_log import log_meta, log_version, read_log, write_log

pytestmark = pytest.mark.unit

LAG = 3  # samples the logged motor columns lead the IMU by
SPIKES = (700, 1500)  # rows with an ERPM spike (motor 2)
MISSING = (900, 901, 2000)  # rows with a missing ERPM (motor 3)
REPEATS = (1200, 1201, 1800)  # rows whose every signal repeats the previous row


def brushless() -> VehicleParams:
    return VehicleParams(mass=0.045, Jxx=2.3951e-5, Jyy=2.3951e-5, Jzz=3.2347e-6,
                         arm_length=0.0353 * np.sqrt(2), k_thrust=3.72e-8, k_drag=7.74e-12,
                         rotor_speed_max=2436.0, rotor_layout="x_crazyflie")


def synthetic_raw(n: int = 3000, seed: int = 0) -> pd.DataFrame:
    """A raw-format log (the dataset README's columns) of a simulated flight: hover speeds
    with noise, 1 s on the ground, airborne, 1 s on the ground."""
    rng = np.random.default_rng(seed)
    v = brushless()
    dt = nd.SAMPLE_DT
    hover = np.sqrt(v.mass * v.gravity / (4 * v.k_thrust))
    omega = hover * (1 + 0.05 * np.sin(np.arange(n)[:, None] * 0.07 + np.arange(4))
                     + 0.02 * rng.standard_normal((n, 4)))
    u = rotor_wrench(omega, v)
    x = np.zeros(13)
    x[2], x[9] = 0.05, 1.0
    states = []
    for k in range(n):
        states.append(x.copy())
        if 100 <= k < n - 100:  # airborne: the physics (zero torques: attitude stays level)
            x = x + dt * quat_xdot(x, np.array([u[k, 0], 0, 0, 0]), v)
            x[2] = 0.5 + 0.05 * np.sin(0.01 * k)
        else:
            x[2] = 0.05
    states = np.array(states)
    erpm = omega * 6 * 60 / (2 * np.pi)
    logged = np.vstack([erpm[LAG:], np.repeat(erpm[-1:], LAG, axis=0)])  # motors lead
    for r in (r for r in SPIKES if r < n):
        logged[r, 1] += 2e5
    for r in (r for r in MISSING if r < n):
        logged[r, 2] = np.nan
    frame = pd.DataFrame({"t": np.arange(n) * dt})
    for i, c in enumerate(("x", "y", "z", "vx", "vy", "vz", "qx", "qy", "qz", "qw",
                           "wx", "wy", "wz")):
        frame[c] = states[:, i]
    for i, m in enumerate(nd.MOTORS):
        frame[f"{m}_erpm"] = logged[:, i]
        frame[f"{m}_thrust"] = np.clip(omega[:, i] / 2500, 0, 1)
    frame["az"] = u[:, 0] / v.mass + 0.05 * rng.standard_normal(n)
    frame["Vbat"] = 3.7
    frame["is_flying"] = 1.0
    for r in (r for r in REPEATS if r < n):
        frame.iloc[r, 1:] = frame.iloc[r - 1, 1:]
    return frame


def write_dataset(tmp_path, frames: dict) -> "pathlib.Path":
    raw = tmp_path / "raw"
    raw.mkdir(parents=True)
    lines = []
    for stem, frame in frames.items():
        frame.to_parquet(raw / f"{stem}.parquet")
        digest = hashlib.sha256((raw / f"{stem}.parquet").read_bytes()).hexdigest()
        lines.append(f"{digest}  {stem}.parquet")
    (raw / "SHA256SUMS").write_text("\n".join(lines) + "\n")
    return tmp_path


def test_importer_end_to_end_finds_the_known_answers(tmp_path):
    root = write_dataset(tmp_path, {"square_20251017_run1": synthetic_raw()})
    [flight] = nd.import_all(root)
    meta = flight.meta
    assert meta["imu_lag"] == LAG and meta["imu_lag_peak"] > 0.9
    # a spike is flagged twice by the jump rule: its step up and its step back down
    assert meta["steps"]["remove_spikes"] == {"spikes": 2 * len(SPIKES), "missing": len(MISSING)}
    assert meta["repeats"]["row"] >= len(REPEATS)
    # the crop: on the ground 1 s either end, less the transients
    lo, hi = meta["crop"]
    assert 100 < lo <= 100 + 100 + 2 and 3000 - 100 - 100 - 2 <= hi < 2900
    log = flight.log
    assert np.all(np.isfinite(log[["omega1", "omega2", "omega3", "omega4"]].to_numpy()))
    assert log["omega2"].max() < 3000  # the spikes are gone
    # aligned: the speeds at row i are those that drove the IMU at row i
    raw = synthetic_raw()
    truth = raw["m1_erpm"].to_numpy()[lo - LAG:hi - LAG] * 2 * np.pi / 360
    assert np.allclose(log["omega1"].to_numpy()[5:-5], truth[5:-5], rtol=1e-12)


def test_v2_log_round_trip_keeps_version_and_metadata(tmp_path):
    root = write_dataset(tmp_path, {"melon_20251017_run1": synthetic_raw()})
    [flight] = nd.import_all(root)
    path = write_log(flight.log, tmp_path / "f.parquet", meta=flight.meta)
    back = read_log(path)
    assert log_version(back) == 2 and log_meta(back)["imu_lag"] == LAG
    assert log_meta(back)["sha256"] == flight.meta["sha256"]


def test_a_weak_lag_takes_the_other_flights_median(tmp_path):
    flat = synthetic_raw(seed=1)
    flat["az"] = np.random.default_rng(5).standard_normal(len(flat))  # no correlation left
    root = write_dataset(tmp_path, {"square_20251017_run1": synthetic_raw(),
                                    "square_20251017_run2": synthetic_raw(seed=2),
                                    "square_20251017_run3": flat})
    flights = {f.stem: f.meta for f in nd.import_all(root)}
    weak = flights["square_20251017_run3"]
    assert weak["imu_lag_weak"] and weak["imu_lag"] == LAG
    assert not flights["square_20251017_run1"]["imu_lag_weak"]


def test_an_altered_or_missing_file_is_one_line(tmp_path):
    root = write_dataset(tmp_path, {"melon_20251017_run1": synthetic_raw()})
    path = root / "raw" / "melon_20251017_run1.parquet"
    path.write_bytes(path.read_bytes() + b"x")
    with pytest.raises(nd.DataError, match="is altered") as exc:
        nd.import_all(root)
    assert "\n" not in str(exc.value) and "KNODE_BENCH_REAL_DATA" in str(exc.value)
    path.unlink()
    with pytest.raises(nd.DataError, match="is missing"):
        nd.import_all(root)


def test_spike_rule_is_the_upstreams():
    e = np.full((10, 4), 1e5)
    e[4, 0] = 2.5e5  # a jump > 1e5: sample 4 and its neighbours go, then are filled
    e[7, 1] = 3.5e5  # > 3e5
    clean, spikes, missing = nd.remove_spikes(e)
    # the jump is counted where it happens (4) and where it comes back (5): 2 + 2
    assert spikes == 4 and missing == 0 and np.all(clean == 1e5)


def test_default_splits_are_the_published_and_disjoint():
    stems = [f"{f}_20251017_run{i}" for f in ("melon", "multisine", "random1", "random2")
             for i in (1, 2, 3, 4)] + [f"square_20251017_run{i}" for i in range(1, 6)]
    s = resolve_splits(stems, ["square", "random1", "random2", "multisine"], None, ["melon"])
    assert s["val"] == ["multisine_20251017_run4", "random1_20251017_run4",
                        "random2_20251017_run4", "square_20251017_run5"]
    assert len(s["train"]) == 13 and len(s["test"]) == 4
    with pytest.raises(ValueError, match="in one split only"):
        resolve_splits(stems, ["square"], None, ["square_20251017_run1"])
    with pytest.raises(ValueError, match="test=lemon is invalid"):
        resolve_splits(stems, ["square"], None, ["lemon"])


def test_fits_recover_known_thrust_and_motor_lag(tmp_path):
    """On the synthetic flight: the thrust coefficient the IMU proxy was made with, and a
    known first-order motor (tau 30 ms, 1 sample delay) from commands to rotor speeds."""
    from scipy.signal import lfilter

    from knode_bench.plants.nanodrone_fits import motor_fit, thrust_fit

    root = write_dataset(tmp_path, {"square_20251017_run1": synthetic_raw()})
    [flight] = nd.import_all(root)
    log = flight.log.copy()
    v = brushless()
    fit = thrust_fit(log, log["imu_az"].to_numpy(), v.mass, 0.01)
    assert fit["k_imu"] == pytest.approx(v.k_thrust, rel=0.01) and fit["r2_imu"] > 0.9
    # commands driving a known motor: omega = lag(1 sample, tau 30 ms) of 400 + 600 c v
    rng = np.random.default_rng(0)
    cmd = np.clip(0.6 + 0.15 * np.sin(np.arange(len(log))[:, None] * 0.05 + np.arange(4))
                  + 0.02 * rng.standard_normal((len(log), 4)), 0.2, 0.95)
    log["vbat"] = 3.7
    static = 400 + 600 * cmd * 3.7
    a = np.exp(-0.01 / 0.03)
    omega = lfilter([1 - a], [1, -a], np.vstack([static[:1], static[:-1]]), axis=0,
                    zi=a * static[:1])[0]
    for i in range(4):
        log[f"motor_cmd{i + 1}"] = cmd[:, i]
        log[f"omega{i + 1}"] = omega[:, i]
    log.attrs = {}  # no import lag to undo
    got = motor_fit(log, 0.01)
    assert got.delay == 1 and got.tau == pytest.approx(0.03) and got.r2 > 0.99 > got.r2_static
