"""Families with vertical motion: analytic derivatives match finite differences, the 3-D
path speed is the commanded one, each leaves the plane as its docstring says, and each
flies a few seconds under nominal MPC through the task's own config."""

from __future__ import annotations

import numpy as np
import pytest

from knode_bench.trajectories import Helix, TiltedLemniscate, Trefoil, WavyCircle
from tests.helpers import check_reference

FAMILIES = {"helix": Helix, "wavy_circle": WavyCircle, "tilted_lemniscate": TiltedLemniscate,
            "trefoil": Trefoil}


@pytest.mark.unit
@pytest.mark.parametrize("cls", FAMILIES.values(), ids=FAMILIES.keys())
@pytest.mark.parametrize("radius,speed", [(2.0, 0.5), (4.0, 1.25), (7.0, 1.75)])
def test_derivatives_and_3d_speed(cls, radius, speed):
    ref = cls(radius, speed, height=1.5, phase=0.4)
    _, s = check_reference(ref, speed)  # derivatives, and the 3-D speed along the path
    assert np.ptp(s.pos[:, 2]) > 0.3  # every family here leaves the plane
    np.testing.assert_allclose(s.vel[0], 0.0, atol=1e-12)  # from hover
    assert s.pos[0, 2] == pytest.approx(ref.curve(np.array([0.4]))[0][0, 2])


@pytest.mark.unit
def test_each_family_has_the_geometry_its_docstring_gives():
    helix = Helix(3.0, 1.0, climb_deg=15.0)
    s = helix.sample(np.array([10.0]))
    assert s.vel[0, 2] == pytest.approx(np.sin(np.radians(15.0)))  # vertical speed, exact
    assert np.hypot(*s.pos[0, :2]) == pytest.approx(3.0)
    down = Helix(3.0, 1.0, climb_deg=-10.0).sample(np.array([10.0]))
    assert down.vel[0, 2] == pytest.approx(-np.sin(np.radians(10.0)))
    t = np.linspace(0.0, 200.0, 40001)
    wavy = WavyCircle(2.0, 1.0, dz=0.5, waves=2, height=1.0).sample(t).pos
    assert wavy[:, 2].min() == pytest.approx(0.5, abs=1e-4)
    assert wavy[:, 2].max() == pytest.approx(1.5, abs=1e-4)
    np.testing.assert_allclose(np.hypot(wavy[:, 0], wavy[:, 1]), 2.0, rtol=1e-12)
    tilted = TiltedLemniscate(4.0, 1.0, tilt_deg=20.0, height=1.0).sample(t).pos
    assert tilted[:, 2].max() - 1.0 == pytest.approx(4.0 * np.sin(np.radians(20.0)), abs=1e-3)
    assert tilted[:, 0].max() == pytest.approx(4.0 * np.cos(np.radians(20.0)), abs=1e-3)
    trefoil = Trefoil(6.0, 1.0, dz=0.5).sample(t).pos
    plan = np.hypot(trefoil[:, 0], trefoil[:, 1])
    assert plan.min() == pytest.approx(2.0, abs=1e-3) and plan.max() == pytest.approx(6.0, abs=1e-3)
    assert np.ptp(trefoil[:, 2]) == pytest.approx(1.0, abs=1e-3)


@pytest.mark.unit
@pytest.mark.parametrize("cls,key,value", [(Helix, "climb_deg", 60.0), (WavyCircle, "dz", -1.0),
                                           (WavyCircle, "waves", 0),
                                           (TiltedLemniscate, "tilt_deg", 75.0),
                                           (Trefoil, "dz", 9.0)])
def test_bad_family_parameters(cls, key, value):
    with pytest.raises(ValueError, match=key):
        cls(3.0, 1.0, **{key: value})


@pytest.mark.integration
@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_flies_under_nominal_mpc_as_a_traj_option(family, tmp_path):
    """tasks.closed_loop traj=<family>: a few seconds under nominal MPC track the 3-D
    reference, whose recorded derivatives match finite differences of its positions."""
    import pandas as pd

    from knode_bench.experiments.closed_loop import run_closed_loop
    from knode_bench.experiments.jobs import run_job
    from tests.conftest import compose_cfg

    cfg = compose_cfg("closed_loop", [f"traj={family}", "radius=3", "speed=1.0", "duration=4.0",
                                      f"output_dir={tmp_path}", "progress=false", "rrd=false"])
    assert run_job(cfg, run_closed_loop)["status"] == "ok"
    steps = pd.read_parquet(tmp_path / "steps.parquet")
    ref = steps[["ref_x", "ref_y", "ref_z"]].to_numpy()
    err = np.linalg.norm(steps[["x", "y", "z"]].to_numpy() - ref, axis=1)
    assert np.ptp(ref[:, 2]) > 0.05 or family == "helix" and np.ptp(ref[:, 2]) > 0.01
    assert err.max() < 0.3  # nominal MPC tracks it (drag is the only mismatch)
    t = steps["t"].to_numpy()
    sample = compose_cfg("closed_loop", [f"traj={family}", "radius=3"]).traj
    from hydra.utils import instantiate

    s = instantiate(sample).sample(t)
    np.testing.assert_allclose(s.pos, ref, atol=1e-9)  # the run flew this reference
    fd = np.gradient(s.pos, t, axis=0)[2:-2]
    np.testing.assert_allclose(fd, s.vel[2:-2], atol=5e-3)


@pytest.mark.unit
def test_each_family_is_a_traj_option_whose_schema_is_its_signature():
    """conf/traj/<family>.yaml composes from the schema generated from the class signature
    (config/schema.py): its keys and defaults are the class's and PathReference's."""
    from hydra.utils import instantiate

    from knode_bench.config.structured import signature_defaults
    from knode_bench.trajectories import PathReference
    from tests.conftest import compose_cfg

    for name, cls in FAMILIES.items():
        node = compose_cfg("closed_loop", [f"traj={name}", "radius=3", "speed=1.25"]).traj
        declared = {**signature_defaults(PathReference), **signature_defaults(cls)}
        assert set(node) - {"_target_"} == set(declared), name
        assert {k: node[k] for k in declared if k not in ("radius", "speed")} == {
            k: v for k, v in declared.items() if k not in ("radius", "speed")}, name
        ref = instantiate(node)
        assert type(ref) is cls and ref.name == name and (ref.radius, ref.speed) == (3.0, 1.25)
