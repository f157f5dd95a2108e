"""Command-line guard: compose and validate every job of a (multi)run before any work.

Hydra's own composition errors span several lines; this turns each bad input into one
line naming the key and the allowed values, exits with status 2 and touches no files.
"""

from __future__ import annotations

import re
import sys
from typing import Callable, Optional, Sequence

from hydra import compose, initialize_config_dir
from hydra.errors import HydraException, MissingConfigException
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from knode_bench.config import CONF_DIR
from knode_bench.config.hydra_private import (detect_calling_file_or_module_from_task_function,
                                              detect_task_name)
from knode_bench.config.loader import memoise_compose
from knode_bench.config.schema import register_configs
from knode_bench.config.sweep import is_sweep, sweep_jobs
from knode_bench.config.validation import ConfigError, validate



def _group_options(group: str) -> list[str]:
    """User-facing options of a group: its YAML files (the *_schema nodes are not options)."""
    opts = sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))
    if not opts:
        raise ConfigError(f"unknown config group '{group}'")
    return opts


def _cover(jobs: list[list[str]], limit: int = 64) -> list[list[str]]:
    """All jobs when few; else a subset in which every key=value of the grid occurs once."""
    if len(jobs) <= limit:
        return jobs
    seen: set[str] = set()
    subset = []
    for job in jobs:
        if not set(job) <= seen:
            subset.append(job)
            seen.update(job)
    return subset


def _jobs(config_name: str, overrides: Sequence[str]) -> list[list[str]]:
    """Every job of the command line: an experiment's hydra.sweeper.params, then the args."""
    plain = [o for o in overrides if not is_sweep(o)]
    try:
        base = compose(config_name=config_name, overrides=plain, return_hydra_config=True)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        raise ConfigError(_one_line(exc, config_name, plain)) from exc
    node = base.hydra.sweeper.get("params")
    params = OmegaConf.to_container(node, resolve=False) if node else {}
    return sweep_jobs(params, overrides)


def _one_line(exc: Exception, config_name: str, overrides: Sequence[str]) -> str:
    msg = str(exc)
    if isinstance(exc, MissingConfigException) or "Could not find" in msg:
        m = re.search(r"Could not (?:find|load) '([^']+)/([^']+)'", msg)
        if m:
            group, option = m.group(1), m.group(2)
            return (f"{group}={option} is not an option; allowed: "
                    f"{', '.join(_group_options(group))}")
    hint = re.search(r"To append to your config use (\S.*)", msg)
    m = re.search(r"Could not override '([^']+)'", msg) or re.search(r"Key '([^']+)'", msg)
    if m:
        key = m.group(1)
        parent = key.rsplit(".", 1)[0] if "." in key else ""
        try:
            base = compose(config_name=config_name,
                           overrides=[o for o in overrides if not o.lstrip("+~").startswith(key)])
            node = OmegaConf.select(base, parent) if parent else base
            names = [k for k in node.keys() if k != "hydra"] if node is not None else []
            keys = ", ".join(names) or f"none ('{parent}' does not exist with these choices)"
        except Exception:  # the rest of the overrides is broken too
            names, keys = [], "see conf/"
        if hint and key.rsplit(".", 1)[-1] in names:  # a mapping replaced by a new mapping
            return (f"{key} cannot be replaced as a whole; allowed: {hint.group(1).strip()} "
                    f"(Hydra adds entries with a leading +), or one entry: +{key}.<name>=<value>")
        where = f"in '{parent}'" if parent else "at the top level"
        return f"unknown key '{key}'; allowed keys {where}: {keys}"
    lines = [line.strip() for line in msg.splitlines() if line.strip()]
    return ": ".join(lines[:2]) if lines else type(exc).__name__


def job_name(task: Optional[Callable] = None) -> str:
    """The ``hydra.job.name`` Hydra gives the jobs of ``task`` (a ``@hydra.main`` function),
    found as ``hydra.main`` finds it; ``'app'`` (``initialize_config_dir``'s) without one."""
    if task is None:
        return "app"
    function = getattr(task, "__wrapped__", task)  # hydra.main keeps it (functools.wraps)
    return detect_task_name(*detect_calling_file_or_module_from_task_function(function))


def preflight(config_name: str, argv: Sequence[str] | None = None,
              task: Optional[Callable] = None) -> None:
    """Check every job the command line asks for; on a bad input print one line, exit 2.

    With ``task`` (the ``@hydra.main`` function that runs them) the checks compose under the
    job name the launch will have, so the launch reuses their compositions (config/loader.py).
    """
    register_configs()
    args = list(sys.argv[1:] if argv is None else argv)
    overrides = [a for a in args if not a.startswith("-") and (
        a.lstrip("+").startswith("hydra.searchpath") or not a.lstrip("+").startswith("hydra"))]
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3",
                                   job_name=job_name(task)):
            memoise_compose()  # the covering jobs differ mostly in values (config/loader.py)
            for job in _cover(_jobs(config_name, overrides)):
                try:
                    cfg = compose(config_name=config_name, overrides=list(job))
                except (HydraException, OmegaConfBaseException, ValueError) as exc:
                    raise ConfigError(_one_line(exc, config_name, job)) from exc
                validate(cfg)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except (HydraException, OmegaConfBaseException) as exc:  # e.g. override syntax
        print(f"error: {_one_line(exc, config_name, overrides)}", file=sys.stderr)
        sys.exit(2)
