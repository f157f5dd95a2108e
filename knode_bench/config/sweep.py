"""The jobs of a Hydra basic-sweeper multirun, expanded the way the sweeper expands them.

The sweeper takes ``hydra.sweeper.params`` (an experiment config's grid) and then the
command line; a key given on the command line replaces the config's value in place, and
the jobs are the Cartesian product in key order (the first key varies slowest).

A study may also name, in ``hydra.sweeper.seed_free``, the jobs whose results cannot
depend on the seed (e.g. ``model=nominal`` on the noise-free simulated plant: no training,
no random draw): each such job runs for the sweep's first seed only (:func:`drop_seed_repeats`),
and the report takes one value per cell for it (the median over its runs) as it always has.

Jobs are launched in the order :func:`leaders_first` gives (``hydra.sweeper.cell_keys``):
the first job of each group of jobs that share their trained models, then the rest.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from hydra.core.override_parser.overrides_parser import OverridesParser

SEED_KEY = "seed"  # the override whose repeats a seed-free job drops


def _value(job: Sequence[str], key: str) -> str | None:
    """The value of ``key`` in a job's overrides (``key=v`` or ``+key=v``), None if absent."""
    for override in job:
        name, sep, value = override.lstrip("+~").partition("=")
        if sep and name == key:
            return value
    return None


def drop_seed_repeats(jobs: Sequence[Sequence[str]],
                      seed_free: Sequence[str] = ()) -> list[list[str]]:
    """The jobs less the repeats of seed-free ones: a job holding every override of one
    entry of ``seed_free`` (an override ``key=value`` or several joined by ``,``) is kept
    only for the first seed of the sweep (the first job's ``seed``); jobs without a seed
    override, and all jobs when ``seed_free`` is empty, stay. The order is kept."""
    selectors = [set(s.split(",")) for s in seed_free]
    seeds = [_value(job, SEED_KEY) for job in jobs]
    first = next((s for s in seeds if s is not None), None)
    out = []
    for job, seed in zip(jobs, seeds):
        plain = {o.lstrip("+") for o in job}
        if seed is not None and seed != first and any(sel <= plain for sel in selectors):
            continue
        out.append(list(job))
    return out


def leaders_first(jobs: Sequence[Sequence[str]],
                  cell_keys: Sequence[str] = ()) -> list[list[str]]:
    """The jobs in launch order: the first job of every group, then the others, each part
    in the given (grid) order. A group is the jobs whose overrides agree but for the
    ``cell_keys`` (the keys that only pick where a model is evaluated: trajectory, radius,
    speed...), so its jobs share their trained models and the group's first job trains
    them. Launched first, those trainings run side by side on the workers; in grid order,
    a worker would often reach a job whose model another worker is still training, and wait
    on the model cache's lock. Which job runs when changes no result (each job builds or
    loads what its config names; tests/experiments/test_launchers.py)."""
    cells = set(cell_keys)
    seen, leaders, followers = set(), [], []
    for job in jobs:
        group = tuple(sorted(o for o in job if o.lstrip("+~").partition("=")[0] not in cells))
        (followers if group in seen else leaders).append(list(job))
        seen.add(group)
    return leaders + followers


def sweep_jobs(params: Mapping[str, object] | None, overrides: Sequence[str],
               seed_free: Sequence[str] = ()) -> list[list[str]]:
    """Override lists of every job of the sweep (params first, command line on top), less
    the seed repeats of ``seed_free`` jobs (:func:`drop_seed_repeats`)."""
    from knode_bench.config.hydra_private import BasicSweeper

    merged = [f"{k}={v}" for k, v in (params or {}).items()] + list(overrides)
    parsed = OverridesParser.create().parse_overrides(merged)
    return drop_seed_repeats(BasicSweeper.split_arguments(parsed, max_batch_size=None)[0],
                             seed_free)


def grid_jobs(sweeper, overrides: Sequence[str], resolve: bool = False) -> list[list[str]]:
    """:func:`sweep_jobs` of a ``hydra.sweeper`` node (its ``params`` and ``seed_free``);
    ``resolve``: resolve interpolations in the params (a composed config's node)."""
    from omegaconf import OmegaConf

    params = sweeper.get("params")
    return sweep_jobs(OmegaConf.to_container(params, resolve=resolve) if params else {},
                      overrides, list(sweeper.get("seed_free") or ()))


def is_sweep(override: str) -> bool:
    """True when one command-line override spans several values (a,b / range() / choice())."""
    return OverridesParser.create().parse_override(override).is_sweep_override()
