"""Every config option composes and instantiates; bad input is one line, exit 2, no work."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf
from hydra.utils import instantiate

from knode_bench.experiments.common import build

from knode_bench.config.cli import preflight
from knode_bench.control.mpc import MPC
from tests.conftest import CONF, ROOT, compose_cfg

pytestmark = pytest.mark.integration

GROUPS = ["vehicle", "drag", "plant", "model", "traj", "mpc", "mocap"]
# options that belong to the cascade (physical-experiment analog): composed in conf/cascade.yaml
CASCADE = {("plant", "rotorpy_se3"), ("plant", "recorded"), ("model", "cf_nominal"),
           ("model", "cf_knode"), ("model", "cf_knode_vel"), ("model", "cf_gp"),
           ("model", "cf_knode_ref"), ("model", "cf_knode_ref_state"),
           ("model", "cf_knode_ref_vel"),
           ("mpc", "cascade")}
# options of the multi-step prediction of recorded flights: composed in conf/multistep.yaml
MULTISTEP = {("plant", "nanodrone"), ("model", "hold"), ("model", "physics"),
             ("model", "physics_rates_held"), ("model", "knode_real"),
             ("model", "knode_real_paper"), ("model", "gp_real"), ("model", "knode_real_vel")}


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


TINY_LEARNED = ["model.data.duration=1.0", "model.data.train=[{radius:3.0,speed:1.0}]"]
TINY_DATA_BY_GENERATOR = {  # data specs without a flight list: their own size keys
    "knode_bench.training.envelope_data.generate": ["model.data.duration=1.0",
                                                    "model.data.flights=1",
                                                    "model.data.validation_flights=1"],
}
TINY_BY_TARGET = {
    "knode_bench.training.build.knode_model": ["model.training.epochs=2",
                                               "model.architecture.hidden=[4]"],
    "knode_bench.training.build.gp_model": ["model.n_points=10", "model.restarts=0"],
}


@pytest.mark.parametrize("group,option", [(g, o) for g in GROUPS for o in options(g)])
def test_every_option_composes_and_instantiates(group, option, tmp_path, monkeypatch):
    cascade = (group, option) in CASCADE or group == "mocap"
    name = "cascade" if cascade else "multistep" if (group, option) in MULTISTEP else "closed_loop"
    base = [f"{group}={option}"]
    if (group, option) == ("plant", "nanodrone") or option in ("knode_real", "knode_real_paper",
                                                                 "knode_real_vel", "gp_real"):
        # a synthetic dataset in the raw format
        from tests.plants.test_nanodrone import synthetic_raw, write_dataset

        monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
        root = write_dataset(tmp_path / "data", {
            f"{f}_20251017_run{i}": synthetic_raw(seed=i) for i in (1, 2)
            for f in ("melon", "multisine", "random1", "random2", "square")})
        base.append(f"plant.root={root}")
    if option.startswith("knode_real"):  # learned on the synthetic flights: tiny (all three)
        base += ["model.training.epochs=1", "model.architecture.hidden=[4]"]
    if (group, option) == ("plant", "recorded"):
        from tests.helpers import synthetic_log

        synthetic_log().to_parquet(tmp_path / "log.parquet")
        base.append(f"plant.flights=[{{path:{tmp_path / 'log.parquet'},split:test}}]")
    cfg = compose_cfg(name, base)
    tiny = (TINY_BY_TARGET.get(cfg[group]["_target_"]) if group == "model"
            and (group, option) not in MULTISTEP else None)
    if tiny is not None:  # learned models: build a tiny one in a scratch cache
        monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path))
        extra = ["model.data.validation=[{radius:0.75,speed:0.5,duration:1.0}]"] if cascade else []
        data = TINY_DATA_BY_GENERATOR.get(cfg.model.data.generator, TINY_LEARNED)
        cfg = compose_cfg(name, [*base, *data, *tiny, *extra])
    assert cfg[group]["_target_"]
    obj = build(cfg, group)
    if group == "mpc":
        vehicle = instantiate(cfg.vehicle)
        model = build(cfg, "model")
        obj = obj(model=model, vehicle=vehicle)
        assert isinstance(obj, MPC) and obj.horizon == cfg.mpc.horizon
    assert obj is not None


@pytest.mark.parametrize("scenario", options("scenario"))
def test_every_scenario_sets_radius_and_speed(scenario):
    cfg = compose_cfg("cascade", [f"scenario={scenario}"])
    assert cfg.scenario == scenario and cfg.radius > 0 and cfg.speed > 0
    traj = instantiate(cfg.traj)
    assert traj.radius == cfg.radius and traj.speed == cfg.speed


def test_cascade_model_on_a_simulated_plant_is_refused():
    from knode_bench.config.validation import ConfigError, validate

    cfg = compose_cfg("train", ["model=cf_knode", *TINY_LEARNED])  # plant: sim_drag
    with pytest.raises(ConfigError, match=re.escape("plant=sim_drag is invalid for the training "
                                                    "data (model.data); allowed: recorded, rotorpy_se3")):
        validate(cfg)


def test_short_keys_reach_the_trajectory():
    cfg = compose_cfg(overrides=["traj=lemniscate", "radius=5", "speed=1.25"])
    traj = instantiate(cfg.traj)
    assert traj.radius == 5.0 and traj.speed == 1.25 and traj.name == "lemniscate"


BAD = [
    (["traj=foo"], "traj=foo is not an option; allowed: " + ", ".join(
        sorted(p.stem for p in (CONF / "traj").glob("*.yaml")))),
    (["mpc=fast"], "mpc=fast is not an option; allowed: cascade, exact, rti, sqp"),
    (["radius=-1"], "radius=-1.0 is invalid; allowed: a number > 0 (m)"),
    (["radius=0"], "radius=0.0 is invalid"),
    (["speed=0"], "speed=0.0 is invalid; allowed: a number > 0 (m/s)"),
    (["mpc.horizon=0"], "mpc.horizon=0 is invalid; allowed: an integer >= 1"),
    (["raduis=3"], "unknown key 'raduis'; allowed keys at the top level: task, seed, output_dir"),
    (["traj.radus=3"], "unknown key 'traj.radus'; allowed keys in 'traj': _target_, radius"),
    (["mpc.dt=0.051"], "mpc.dt=0.051 is invalid; allowed: a multiple of plant.sample_dt"),
    (["radius=abc"], "radius=abc"),
    (["-m", "radius=2,-3"], "radius=-3.0 is invalid"),  # every sweep job is checked first
]


@pytest.mark.parametrize("argv,expected", BAD)
def test_bad_input_is_one_line(argv, expected, capsys):
    with pytest.raises(SystemExit) as exc:
        preflight("closed_loop", argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ")
    assert expected in err


def test_good_input_passes_preflight():
    preflight("closed_loop", ["-m", "traj=circle,lemniscate", "radius=2,4"])


def test_command_line_error_writes_nothing(tmp_path: Path):
    run_dir = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "tasks.closed_loop", "speed=0",
                           f"hydra.run.dir={run_dir}"], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "error: speed=0.0 is invalid; allowed: a number > 0 (m/s)"
    assert not run_dir.exists()


def test_the_paper_protocol_and_each_ablation_level_change_only_their_factor():
    from omegaconf import OmegaConf

    from knode_bench.training.build import model_key

    ours = compose_cfg("closed_loop", ["model=knode_paper"])
    paper = compose_cfg("closed_loop", ["+protocol=paper", "model=knode_paper"])
    assert paper.drag.rotor_form == "constant" and ours.drag.rotor_form == "linear"
    assert paper.model.data.plant.drag.rotor_form == "constant"  # the models' data follow
    same = lambda a, b, key: OmegaConf.select(a, key) == OmegaConf.select(b, key)  # noqa: E731
    assert same(ours, paper, "mpc") and same(ours, paper, "model.architecture")

    def level(name, task="closed_loop", study="protocol_ablation"):
        return compose_cfg(task, [f"+experiment={study}", "model=knode_paper",
                                  f"ablation={name}"])

    base = level("base")
    centre = compose_cfg("closed_loop", ["drag=paper_constant", "model=knode_paper"])
    assert base.drag == centre.drag  # the screening's centre, whatever protocol=paper takes
    # protocol=paper's sizes are one screened level's (its verdict's closest: paper_closest)
    names = [p.stem for p in (ROOT / "conf" / "ablation").glob("*.yaml")
             if p.stem != "window_long"]  # open loop only
    assert [n for n in names if level(n).drag == paper.drag] == ["rotor_cd_mid"]
    # our linear rotor drag at the drag_linear level is single runs' default: the same models
    linear = level("drag_linear")
    assert linear.drag == ours.drag
    assert model_key("KNODEModel", linear.model) == model_key("KNODEModel", ours.model)
    assert level("rotor_cd_pos").drag.rotor_cd == -base.drag.rotor_cd
    assert level("fuselage_double").drag.fuselage_cd == 2 * base.drag.fuselage_cd
    unit = level("mpc_unit")
    assert list(unit.mpc.weights.pos) == [1.0] * 3 and unit.drag == base.drag
    assert model_key("KNODEModel", unit.model) == model_key("KNODEModel", base.model)
    window = level("window_long", "open_loop", "protocol_ablation_open_loop")
    assert window.window == 2.0 and window.drag == base.drag
    coarse = level("dtw_coarse")
    assert coarse.dtw_dt == 0.05 and coarse.drag == base.drag
    assert model_key("KNODEModel", coarse.model) == model_key("KNODEModel", base.model)
    both = level("rotor_cd_large_fuselage_double").drag  # the factorial's fourth corner
    assert (both.rotor_cd, both.fuselage_cd) == (level("rotor_cd_large").drag.rotor_cd,
                                                 level("fuselage_double").drag.fuselage_cd)



def test_recipe_levels_change_only_the_paper_recipe():
    """data_phases, data_laps and inputs_velocity change what the paper's recipe reads
    (paper_recipe): the learned models' flights, inputs and epochs (the data levels at the
    centre's gradient steps), not the plant, the MPC or nominal MPC's job; with no level the
    recipe is the printed one (the flights and inputs the models were always keyed by)."""
    from knode_bench.training.build import model_key
    from knode_bench.training.data import dataset_key

    def level(name, model="knode_paper"):
        return compose_cfg("closed_loop", ["+experiment=protocol_ablation", f"model={model}",
                                           f"ablation={name}"])

    base, gp_base = level("base"), level("base", "gp")
    flights = OmegaConf.to_container(base.model.data.train, resolve=True)  # as printed
    assert flights == [{"radius": 3.0, "speed": 1.0, "phase": 0.0, "duration": None},
                       {"radius": 6.0, "speed": 1.0, "phase": 0.0, "duration": None}]
    assert len(base.model.architecture.inputs) == 16 and base.model.training.epochs == 200
    batches = lambda cfg: sum(round((f["duration"] or cfg.model.data.duration) / 0.002)  # noqa: E731
                              for f in OmegaConf.to_container(cfg.model.data.train,
                                                              resolve=True)) / 500
    steps = batches(base) * base.model.training.epochs
    for name in ("data_phases", "data_laps"):
        cfg, gp = level(name), level(name, "gp")
        assert cfg.drag == base.drag and cfg.mpc == base.mpc
        assert abs(batches(cfg) * cfg.model.training.epochs / steps - 1) < 0.01, name
        assert dataset_key(cfg.model.data) != dataset_key(base.model.data)
        assert dataset_key(gp.model.data) == dataset_key(cfg.model.data)  # GP: the same data
        assert model_key("GPModel", gp.model) != model_key("GPModel", gp_base.model)
    phases = OmegaConf.to_container(level("data_phases").model.data.train, resolve=True)
    assert sorted({f["phase"] for f in phases}) == [0.0, np.pi]
    vel = level("inputs_velocity")
    assert list(vel.model.architecture.inputs) == ["vx", "vy", "vz"]
    assert dataset_key(vel.model.data) == dataset_key(base.model.data)
    assert model_key("GPModel", level("inputs_velocity", "gp").model) == model_key(
        "GPModel", gp_base.model)  # the GP of the centre
    nominal = [level(n, "nominal") for n in ("base", "data_laps", "inputs_velocity")]
    assert all(OmegaConf.select(c, "model") == nominal[0].model for c in nominal)


def test_an_unknown_paper_recipe_key_is_one_line(tmp_path):
    from tests.conftest import ROOT

    proc = subprocess.run([sys.executable, "-m", "tasks.closed_loop", "paper_recipe={inputz: [vx]}",
                           f"hydra.run.dir={tmp_path}/run"], cwd=ROOT, capture_output=True,
                          text=True)
    assert proc.returncode == 2 and not (tmp_path / "run").exists()
    assert proc.stderr.strip().splitlines()[-1] == (
        "error: paper_recipe.inputz=['vx'] is invalid; allowed: train, inputs, epochs")


def test_the_paper_scope_simulation_studies_fly_the_paper_protocol():
    """The report's first table is the paper's method under the paper's protocol (#13): every
    paper-scope study on the simulated plant composes protocol=paper's drag, its models'
    data follow, and the gap analysis's closest level (rotor_cd_mid) reuses their models."""
    import yaml

    from knode_bench.training.build import model_key

    paper = compose_cfg("closed_loop", ["+protocol=paper", "model=knode_paper"])
    tasks = {"train_models": "train", "open_loop_grid": "open_loop",
             "closed_loop_grid": "closed_loop", "fig5_trajectories": "closed_loop",
             "sample_complexity": "closed_loop", "sample_complexity_steps": "closed_loop",
             "sample_complexity_draws": "closed_loop"}
    for study, task in tasks.items():
        cfg = compose_cfg(task, [f"+experiment={study}", "model=knode_paper"])
        assert cfg.drag == paper.drag, study
        assert cfg.model.data.plant.drag == paper.drag, study
    scopes = {p.stem: yaml.safe_load(p.read_text()).get("meta", {}).get("scope")
              for p in (ROOT / "conf" / "experiment").glob("*.yaml")}
    simulated = {s for s, scope in scopes.items() if scope == "paper"
                 and not s.startswith("physical")}  # the physical analog flies RotorPy
    assert simulated <= set(tasks)
    grid = compose_cfg("closed_loop", ["+experiment=closed_loop_grid", "model=knode_paper"])
    closest = compose_cfg("closed_loop", ["+experiment=protocol_ablation", "model=knode_paper",
                                          "ablation=rotor_cd_mid"])
    assert model_key("KNODEModel", closest.model) == model_key("KNODEModel", grid.model)


def test_the_physical_analog_flies_each_trained_model_five_times():
    """model_seed = seed mod 3 (the mod resolver): the 15 run seeds of a cell fly the three
    models physical_models trains, five runs each; the run seed stays the noise seed."""
    from collections import Counter

    seeds = []
    for seed in range(15):
        cfg = compose_cfg("cascade", ["+experiment=physical_analog", "model=cf_knode",
                                      f"seed={seed}"])
        assert cfg.seed == seed and cfg.model.seed == cfg.model_seed == seed % 3
        seeds.append(cfg.model.seed)
    assert Counter(seeds) == {0: 5, 1: 5, 2: 5}
    node = OmegaConf.load(ROOT / "conf" / "experiment" / "physical_models.yaml")
    assert str(node.hydra.sweeper.params.seed) == "0,1,2"
    vel = compose_cfg("cascade", ["+experiment=physical_analog", "model=cf_knode_vel"])
    full = compose_cfg("cascade", ["+experiment=physical_analog", "model=cf_knode"])
    assert list(vel.model.architecture.inputs) == ["vx", "vy", "vz"]
    assert list(full.model.architecture.inputs) == ["x", "y", "z", "vx", "vy", "vz",
                                                    "ax", "ay", "az"]
    assert vel.model.data == full.model.data  # the same logs
