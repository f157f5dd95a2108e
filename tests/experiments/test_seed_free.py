"""Seed-free jobs: a study's ``hydra.sweeper.seed_free`` jobs run for the first seed only,
which is right only if their results cannot depend on the seed. Proved here by flying each
study's seed-free jobs with two seeds (a short flight in two cells) and comparing every
non-timing metric, and by the sweep expansion the sweeper, the pipeline and sweep.json share."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from knode_bench.config import CONF_DIR
from knode_bench.config.sweep import drop_seed_repeats, sweep_jobs
from knode_bench.experiments.closed_loop import run_closed_loop
from tests.conftest import compose_cfg
from tests.experiments.test_studies import TIMING


def seed_free_studies() -> list[tuple[str, list[str]]]:
    out = []
    for path in sorted((CONF_DIR / "experiment").glob("*.yaml")):
        node = OmegaConf.load(path)
        selectors = OmegaConf.select(node, "hydra.sweeper.seed_free")
        if selectors:
            out.append((path.stem, [str(s) for s in selectors]))
    return out


@pytest.mark.unit
def test_repeats_of_seed_free_jobs_are_dropped_in_order():
    jobs = sweep_jobs({"radius": "2,3", "model": "nominal,gp", "seed": "1,2"}, [],
                      ["model=nominal"])
    assert jobs == [["radius=2", "model=nominal", "seed=1"], ["radius=2", "model=gp", "seed=1"],
                    ["radius=2", "model=gp", "seed=2"], ["radius=3", "model=nominal", "seed=1"],
                    ["radius=3", "model=gp", "seed=1"], ["radius=3", "model=gp", "seed=2"]]
    assert drop_seed_repeats(jobs) == jobs  # nothing seed-free: every job stays
    # a selector of several overrides needs all of them; jobs without a seed stay
    two = [["model=nominal", "plant=a", "seed=0"], ["model=nominal", "plant=b", "seed=1"],
           ["model=nominal", "plant=a", "seed=1"], ["model=nominal"]]
    assert drop_seed_repeats(two, ["model=nominal,plant=a"]) == [two[0], two[1], two[3]]


@pytest.mark.unit
def test_study_grids_keep_every_other_job():
    for study, selectors in seed_free_studies():
        node = OmegaConf.load(CONF_DIR / "experiment" / f"{study}.yaml")
        params = OmegaConf.to_container(node.hydra.sweeper.params)
        full, kept = sweep_jobs(params, []), sweep_jobs(params, [], selectors)
        dropped = [j for j in full if j not in kept]
        assert dropped and all(any(set(s.split(",")) <= set(j) for s in selectors)
                               for j in dropped), study
        assert all("seed=" + str(params["seed"]).split(",")[0] not in j for j in dropped)


# the real flights' seed-free predictors need the real data: tests/experiments/
# test_real_flights.py checks them (their point estimates; the bootstrap draws with the seed)
CLOSED_LOOP = [(s, sel) for s, sel in seed_free_studies()
               if OmegaConf.load(CONF_DIR / "experiment" / f"{s}.yaml").meta.task == "closed_loop"]


@pytest.mark.integration
@pytest.mark.parametrize("study,selectors", CLOSED_LOOP)
def test_seed_free_jobs_do_not_depend_on_the_seed(tmp_path, study, selectors):
    node = OmegaConf.load(CONF_DIR / "experiment" / f"{study}.yaml")
    assert node.meta.task == "closed_loop", "only closed-loop studies' seed-free jobs are tested"
    grid = node.hydra.sweeper.params
    first = {k: str(v).split(",")[0] for k, v in grid.items()}
    first.pop("seed")
    seeds = str(grid.seed).split(",")
    for selector in selectors:
        cell = {**first, **dict(s.split("=", 1) for s in selector.split(","))}
        metrics = []
        for seed in (seeds[0], seeds[-1]):
            cfg = compose_cfg(overrides=[f"+experiment={study}", *(f"{k}={v}" for k, v in
                                                                   cell.items()),
                                         f"seed={seed}", "duration=2.0", "rrd=false",
                                         # an in-flight event inside the short flight
                                         *(["event.time=1.0"] if "event" in grid else []),
                                         "progress=false", f"output_dir={tmp_path / seed}"])
            m = run_closed_loop(cfg)["metrics"]
            metrics.append({k: v for k, v in m.items() if k not in TIMING})
        a, b = metrics
        assert a.keys() == b.keys() and all(  # NaN (e.g. not recovered) equals NaN
            a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a), (study, selector)


@pytest.mark.unit
def test_sweeper_yaml_is_the_sweepers_signature():
    import inspect

    from hydra_plugins.knode_bench_sweeper import SkippingSweeper

    node = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "hydra" / "sweeper" / "skipping.yaml"))
    assert node.pop("_target_") == "hydra_plugins.knode_bench_sweeper.SkippingSweeper"
    sig = inspect.signature(SkippingSweeper.__init__).parameters
    assert set(node) == set(sig) - {"self"}
    for name, value in node.items():
        default = sig[name].default
        assert value == (list(default) if isinstance(default, tuple) else default), name
