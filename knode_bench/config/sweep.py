"""The jobs of a Hydra basic-sweeper multirun, expanded the way the sweeper expands them.

The sweeper takes ``hydra.sweeper.params`` (an experiment config's grid) and then the
command line; a key given on the command line replaces the config's value in place, and
the jobs are the Cartesian product in key order (the first key varies slowest).
"""

from __future__ import annotations

from typing import Mapping, Sequence

from hydra.core.override_parser.overrides_parser import OverridesParser


def sweep_jobs(params: Mapping[str, object] | None, overrides: Sequence[str]) -> list[list[str]]:
    """Override lists of every job of the sweep (params first, command line on top)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

    merged = [f"{k}={v}" for k, v in (params or {}).items()] + list(overrides)
    parsed = OverridesParser.create().parse_overrides(merged)
    return BasicSweeper.split_arguments(parsed, max_batch_size=None)[0]


def is_sweep(override: str) -> bool:
    """True when one command-line override spans several values (a,b / range() / choice())."""
    return OverridesParser.create().parse_override(override).is_sweep_override()
