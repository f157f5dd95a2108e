"""A job's config, read-only and resolved once while the job runs.

Hashing a job (its id, its skip key), validating it, writing its ``config.yaml`` and
building its components (vehicle, trajectory, plant, model, MPC) each need the config or a
node of it resolved to plain data: ~3-20 ms apiece with OmegaConf. Inside
:func:`frozen_job` the config is read-only, so the resolved copy cannot go stale and is
computed once; outside it :func:`resolved` resolves afresh every time.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

from omegaconf import DictConfig, OmegaConf

_FROZEN: dict[int, tuple[DictConfig, list]] = {}  # id(cfg) -> (cfg, [resolved or nothing])


@contextmanager
def frozen_job(cfg: DictConfig) -> Iterator[DictConfig]:
    """While inside: ``cfg`` is read-only and :func:`resolved` resolves it once."""
    if id(cfg) in _FROZEN:  # nested (a job body calling another): the outer scope holds it
        yield cfg
        return
    flag = cfg._get_node_flag("readonly")
    OmegaConf.set_readonly(cfg, True)
    _FROZEN[id(cfg)] = (cfg, [])
    try:
        yield cfg
    finally:
        _FROZEN.pop(id(cfg), None)
        OmegaConf.set_readonly(cfg, flag)


def _frozen(cfg: DictConfig) -> tuple[DictConfig, list] | None:
    """``cfg``'s entry while it is inside :func:`frozen_job` (None otherwise, or when
    another config has since taken its id)."""
    entry = _FROZEN.get(id(cfg))
    return entry if entry is not None and entry[0] is cfg else None


def resolved(cfg: DictConfig) -> dict[str, Any]:
    """``OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)`` (a value not set
    stays '???'). Inside :func:`frozen_job` the same dict every time: do not change it."""
    entry = _frozen(cfg)
    if entry is None:
        return OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    if not entry[1]:
        entry[1].append(OmegaConf.to_container(cfg, resolve=True, enum_to_str=True))
    return entry[1][0]


def resolved_node(cfg: DictConfig, key: str) -> Any:
    """``cfg[key]`` resolved to plain data (``OmegaConf.to_container(cfg[key],
    resolve=True)`` for a node, the value itself otherwise). Inside :func:`frozen_job` it is
    the subtree of :func:`resolved`'s dict (resolved once for the job; do not change it)."""
    if _frozen(cfg) is not None:
        return resolved(cfg)[key]
    node = cfg[key]
    return OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else node
