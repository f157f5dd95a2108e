"""The memoising config loader composes exactly what Hydra's own loader composes."""

from __future__ import annotations

import itertools
import sys

import pandas as pd
import pytest
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.utils import create_config_search_path
from hydra.types import RunMode
from omegaconf import DictConfig, ListConfig, OmegaConf

from knode_bench.config import CONF_DIR
from knode_bench.config.schema import register_configs
from knode_bench.config.loader import MemoConfigLoader

pytestmark = pytest.mark.integration


def same_tree(a, b, where="cfg") -> None:
    """Assert two OmegaConf trees equal node by node: types, flags, metadata and values
    (not the resolver cache: ``${now:}`` of two compositions; a sweep job's is the master
    config's, copied over by Hydra's load_sweep_config)."""
    assert type(a) is type(b), where
    meta_a, meta_b = ({k: v for k, v in vars(n._metadata).items() if k != "resolver_cache"}
                      for n in (a, b))
    assert meta_a == meta_b, where
    if isinstance(a, (DictConfig, ListConfig)):
        content_a, content_b = a.__dict__["_content"], b.__dict__["_content"]
        assert type(content_a) is type(content_b), where
        if isinstance(content_a, dict):
            assert list(content_a) == list(content_b), where
            for key in content_a:
                same_tree(content_a[key], content_b[key], f"{where}.{key}")
        elif isinstance(content_a, list):
            assert len(content_a) == len(content_b), where
            for k, (x, y) in enumerate(zip(content_a, content_b)):
                same_tree(x, y, f"{where}[{k}]")
        else:
            assert content_a == content_b, where
    else:
        assert a._val == b._val and type(a._val) is type(b._val), where


def _loaders():
    register_configs()
    path = create_config_search_path(str(CONF_DIR))
    memo = MemoConfigLoader(path)
    memo._memo.clear()
    return ConfigLoaderImpl(path), memo


@pytest.mark.parametrize("config_name, experiment, grid", [
    ("closed_loop", "closed_loop_grid", dict(seed=[0, 1], model=["nominal", "knode"],
                                             traj=["circle", "lemniscate"], radius=[2, 5])),
    ("open_loop", "open_loop_grid", dict(model=["gp", "knode_paper"], speed=[0.5, 1.75])),
    ("train", "train_models", dict(seed=[0, 2], model=["knode", "gp"])),
])
def test_memo_composition_equals_hydra(config_name, experiment, grid, tmp_path):
    plain, memo = _loaders()
    head = [f"+experiment={experiment}", f"study_root={tmp_path}", "hydra.launcher.n_jobs=2"]
    jobs = [[f"{k}={v}" for k, v in zip(grid, values)]
            for values in itertools.product(*grid.values())]
    for job in jobs + jobs[:1]:  # the last one is a memo hit of the first
        want = plain.load_configuration(config_name, head + job, RunMode.RUN)
        got = memo.load_configuration(config_name, head + job, RunMode.RUN)
        assert OmegaConf.to_yaml(got) == OmegaConf.to_yaml(want), job
        same_tree(got, want)  # the memo's copy (an unpickling) down to flags and metadata
    groups = [k for k in grid if k == "model" or k == "traj"]
    assert len(memo._memo) == len(list(itertools.product(*(grid[g] for g in groups))))


def test_memo_copies_are_independent(tmp_path):
    _, memo = _loaders()
    args = ["+experiment=closed_loop_grid", f"study_root={tmp_path}"]
    a = memo.load_configuration("closed_loop", args + ["radius=2"], RunMode.RUN)
    a.hydra.job.num = 7
    b = memo.load_configuration("closed_loop", args + ["radius=3"], RunMode.RUN)
    assert (a.radius, b.radius) == (2, 3)
    assert OmegaConf.is_missing(b.hydra.job, "num")
    assert b.hydra.overrides.task == args + ["radius=3"]


def test_the_memo_is_the_processes_not_the_instances(tmp_path):
    """Launchers pickle the loader with each job: a copy must find the compositions."""
    _, memo = _loaders()
    args = ["+experiment=closed_loop_grid", f"study_root={tmp_path}"]
    memo.load_configuration("closed_loop", args + ["radius=2"], RunMode.RUN)
    assert not any("memo" in k for k in vars(memo))  # nothing of it travels in a pickle
    again = MemoConfigLoader(memo.config_search_path)  # what a worker unpickles
    assert len(again._memo) == 1
    again.load_configuration("closed_loop", args + ["radius=3"], RunMode.RUN)
    assert len(memo._memo) == 1


def test_memo_skipped_for_searchpath_and_group_keys(tmp_path):
    _, memo = _loaders()
    memo.load_configuration("closed_loop", [f"hydra.searchpath=[file://{tmp_path}]"],
                            RunMode.RUN)
    assert len(memo._memo) == 0  # composed by Hydra as usual
    parsed = memo.load_configuration("closed_loop", ["model=gp"], RunMode.RUN)
    assert parsed.model.name == "gp"
    assert len(memo._memo) == 1 and ("model=gp",) in [k[1] for k in memo._memo]


def test_hydra_mode_from_shell_and_job_name_compose_as_hydra_does(tmp_path):
    """The launch's compositions (``hydra.mode=MULTIRUN``, ``from_shell``) share the
    preflight's bases and still equal Hydra's own; another job name is another base."""
    from hydra.core.utils import JobRuntime

    plain, memo = _loaders()
    head = [f"+experiment=closed_loop_grid", f"study_root={tmp_path}"]
    runtime = JobRuntime.instance()
    saved = runtime.get("name")
    try:
        for name in ("closed_loop", "other"):
            runtime.set("name", name)
            for extra, from_shell in (([], False), (["hydra.mode=MULTIRUN"], True),
                                      (["hydra.mode=MULTIRUN", "hydra.sweep.dir=x"], False)):
                job = extra + head + ["model=gp", "radius=4"]
                want = plain.load_configuration("closed_loop", job, RunMode.RUN, from_shell)
                got = memo.load_configuration("closed_loop", job, RunMode.RUN, from_shell)
                assert OmegaConf.to_yaml(got) == OmegaConf.to_yaml(want), (name, job)
                same_tree(got, want)
                assert got.hydra.job.name == name
        assert len(memo._memo) == 2  # one base per job name, whatever hydra.mode and shell
    finally:
        runtime.set("name", saved)


def test_a_sweep_composes_each_base_once(tmp_path, monkeypatch):
    """A study composes each combination of group choices once: the preflight checks its
    jobs under the job name the launch gives them, and the launch (Hydra's
    load_sweep_config, with hydra.mode=MULTIRUN) copies those compositions."""
    from knode_bench.experiments.pipeline import run_in_process

    composed = []
    hydras = ConfigLoaderImpl._load_configuration_impl

    def counted(self, config_name, overrides, *args, **kwargs):
        if isinstance(self, MemoConfigLoader):  # the memo's own compositions (its misses)
            composed.append(tuple(overrides))
        return hydras(self, config_name, overrides, *args, **kwargs)

    monkeypatch.setattr(ConfigLoaderImpl, "_load_configuration_impl", counted)
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delitem(sys.modules, "tasks.closed_loop", raising=False)  # runpy runs it afresh
    _loaders()  # an empty memo
    code = run_in_process([sys.executable, "-m", "tasks.closed_loop", "-m",
                           "+experiment=closed_loop_grid", f"study_root={tmp_path}",
                           "model=nominal", "traj=circle,lemniscate", "radius=2,5", "speed=1.0",
                           "seed=0", "duration=0.5", "hydra.launcher.n_jobs=1"])  # jobs here
    assert code == 0
    jobs = pd.read_parquet(tmp_path / "closed_loop_grid" / "jobs.parquet")
    assert len(jobs) == 4 and (jobs["status"] == "ok").all()
    names = [OmegaConf.load(f).hydra.job.name
             for f in (tmp_path / "closed_loop_grid").glob("*/.hydra/hydra.yaml")]
    assert names == ["closed_loop"] * 4  # the name hydra.main gives them
    # the preflight's grid (the study's overrides alone) and one per traj; not again per job
    assert composed == [("+experiment=closed_loop_grid", "model=nominal"),
                        ("traj=circle", "model=nominal", "+experiment=closed_loop_grid"),
                        ("traj=lemniscate", "model=nominal", "+experiment=closed_loop_grid")]
