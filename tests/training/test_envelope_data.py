"""data=envelope: random smooth paths over the grids' envelope that follow no evaluation
reference (geometric check), reproducible from the spec's seed, and flyable by the
generate_data task."""

from __future__ import annotations

import numpy as np
import pytest
from hydra.utils import instantiate

from knode_bench.training.envelope_data import design
from tests.conftest import ROOT, compose_cfg

GRID_RADII = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0)  # m, the closed-loop grid's
GRID_SPEEDS = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75)  # m/s
DT = 0.05  # s between compared reference samples
TUBE = 0.2  # m
LONGEST = 2.0  # s a training reference may stay within TUBE of an evaluation reference


def _spec(*overrides):
    return compose_cfg("generate_data", ["data=envelope", *overrides]).data


def _longest_shared_run(a: np.ndarray, b: np.ndarray) -> int:
    """Longest run of samples (a[i+k], b[j+k]), k = 0.., within TUBE: the best rigid time
    shift j - i, by dynamic programming along the diagonals of the distance table."""
    from scipy.spatial.distance import cdist

    near = cdist(a, b) < TUBE
    if not near.any():
        return 0
    n, m = near.shape
    rows, cols = np.nonzero(near)  # skew: column j - i + n - 1 holds one time shift
    skew = np.zeros((n, n + m - 1), bool)
    skew[rows, cols - rows + n - 1] = True
    count = np.cumsum(skew, axis=0)
    last_gap = np.maximum.accumulate(np.where(skew, 0, count), axis=0)
    return int((count - last_gap).max())


@pytest.mark.unit
def test_the_design_is_fixed_by_the_specs_seed_and_meets_its_limits():
    spec = _spec()
    a, b = design(spec, "train", 4), design(spec, "train", 4)
    assert all(np.array_equal(p.coefficients, q.coefficients) for p, q in zip(a, b))
    other = design(_spec("data.seed=1"), "train", 4)
    assert not np.array_equal(a[0].coefficients, other[0].coefficients)
    val = design(spec, "val", 2)
    assert not np.array_equal(a[0].coefficients, val[0].coefficients)
    paths = design(spec, "train", int(spec.flights))
    speeds = np.array([p.speed for p in paths])
    assert speeds.min() >= 0.5 and speeds.max() <= 1.75 and np.ptp(speeds) > 0.8  # stratified
    t = np.arange(0.0, float(spec.duration), 0.01)
    for p in paths:
        s = p.sample(t)
        cruise = np.linalg.norm(s.vel, axis=1)[t > p.ramp_time]
        np.testing.assert_allclose(cruise, p.speed, rtol=1e-6)
        assert np.linalg.norm(s.acc, axis=1).max() <= float(spec.max_acc) + 1e-6
    vel = np.vstack([p.sample(t).vel for p in paths])
    heading = np.degrees(np.arctan2(vel[:, 1], vel[:, 0]))
    assert np.histogram(heading, bins=8, range=(-180, 180))[0].min() > 0  # every heading
    assert vel[:, 2].min() < -0.2 and vel[:, 2].max() > 0.2  # climbs and descents


@pytest.mark.unit
def test_no_training_flight_follows_an_evaluation_reference():
    """No training reference stays within 0.2 m of any evaluation reference (every traj=
    option at the grids' radii and speeds, 20 s) for more than 2 s, at the best rigid shift
    in time; the check itself finds a copied reference."""
    spec = _spec()
    t_train = np.arange(0.0, float(spec.duration), DT)
    train = [p.sample(t_train).pos for split, n in (("train", int(spec.flights)),
                                                      ("val", int(spec.validation_flights)))
             for p in design(spec, split, n)]
    t_eval = np.arange(0.0, 20.0, DT)
    families = sorted(p.stem for p in (ROOT / "conf" / "traj").glob("*.yaml"))
    assert {"circle", "lemniscate", "helix", "trefoil"} <= set(families)
    worst = 0
    for family in families:
        node = compose_cfg("closed_loop", [f"traj={family}"]).traj
        for radius in GRID_RADII:
            for speed in GRID_SPEEDS:
                ref = instantiate(node, radius=radius, speed=speed).sample(t_eval).pos
                for pos in train:
                    worst = max(worst, _longest_shared_run(pos, ref))
    assert worst * DT <= LONGEST, f"a training flight follows an evaluation one for {worst * DT} s"
    copy = instantiate(compose_cfg("closed_loop", ["traj=circle", "radius=3"]).traj)
    assert _longest_shared_run(copy.sample(t_train).pos, copy.sample(t_eval).pos) * DT > LONGEST


@pytest.mark.integration
def test_generate_data_flies_the_envelope_design(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    from knode_bench.experiments.generate_data import run_generate_data

    cfg = compose_cfg("generate_data", ["data=envelope", "data.flights=2",
                                        "data.validation_flights=1", "data.duration=1.0",
                                        f"output_dir={tmp_path / 'd'}"])
    run_generate_data(cfg)
    import pandas as pd

    frame = pd.read_parquet(tmp_path / "d" / "data.parquet")
    assert sorted(frame.split.unique()) == ["train", "val"]
    assert frame.traj_id.nunique() == 3 and frame.traj_id.str.contains("random_smooth").all()
    assert len(frame) == 3 * 500 and np.isfinite(frame.filter(like="v").to_numpy(float)).all()


@pytest.mark.unit
def test_the_recommended_knode_is_the_planar_variants_network_on_the_envelope_data():
    ours = compose_cfg("closed_loop", ["model=knode"]).model
    planar = compose_cfg("closed_loop", ["model=knode_extended"]).model
    assert ours.architecture == planar.architecture and ours.name == "knode"
    assert ours.data.generator.endswith("envelope_data.generate")
    assert planar.data.generator.endswith("training.data.generate")


@pytest.mark.unit
def test_the_envelope_data_flies_no_shape_and_a_lofo_model_leaves_out_its_own_family():
    from knode_bench.training.envelope_data import shape_flights

    assert shape_flights(_spec()) == [] and not _spec().shapes  # no evaluation family
    every = {type(p).__name__ for p in
             shape_flights(compose_cfg("closed_loop", ["model=knode_shapes"]).model.data)}
    assert every == {"Circle", "Lemniscate", "Helix", "WavyCircle", "TiltedLemniscate",
                     "Trefoil"}
    for traj, cls in (("helix", "Helix"), ("circle", "Circle")):
        data = compose_cfg("closed_loop", ["model=knode_lofo", f"traj={traj}"]).model.data
        flown = shape_flights(data)
        assert {type(p).__name__ for p in flown} == every - {cls}
        assert all((p.radius, p.speed) == (4.5, 1.25) for p in flown)  # not a grid cell


@pytest.mark.integration
def test_shape_flights_are_training_flights_after_the_envelope_design(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    from knode_bench.experiments.generate_data import run_generate_data

    cfg = compose_cfg("generate_data", [
        "data=envelope_shapes", "data.flights=1", "data.validation_flights=1",
        "data.duration=1.0", "~data.shapes.wavy_circle", "~data.shapes.tilted_lemniscate",
        "~data.shapes.trefoil", "~data.shapes.lemniscate",
        "data.leave_out=knode_bench.trajectories.Helix", f"output_dir={tmp_path / 'd'}"])
    run_generate_data(cfg)
    import pandas as pd

    frame = pd.read_parquet(tmp_path / "d" / "data.parquet")
    ids = sorted(frame.traj_id.unique())  # the helix is left out
    assert [i.rsplit("_r", 1)[0] for i in ids] == ["train0_random_smooth", "train1_circle",
                                                  "val0_random_smooth"]
    assert ids[1] == "train1_circle_r4.5_v1.25"
    assert set(frame[frame.traj_id == ids[1]].split) == {"train"}
