"""Pieces every task shares: the output directory and component instantiation."""

from __future__ import annotations

import hashlib
import inspect
import json
import os
from collections import OrderedDict
from pathlib import Path
from typing import Any, Mapping, Optional

from hydra.utils import get_object, instantiate
from omegaconf import DictConfig, OmegaConf

from knode_bench.config.resolved import resolved_node
from knode_bench.config.validation import validate
from knode_bench.records.cache import METADATA_KEYS, cache_root

REUSE_SIZE = 32  # built components a process keeps (least recently used dropped first)
_REUSED: "OrderedDict[str, tuple[Any, tuple]]" = OrderedDict()


def output_dir(cfg: DictConfig) -> Path:
    """cfg.output_dir if set (tests), else Hydra's run directory (job.chdir=False)."""
    if cfg.get("output_dir"):
        return Path(cfg.output_dir)
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        return Path(HydraConfig.get().runtime.output_dir)
    raise ValueError("output_dir is not set and no Hydra run directory exists; "
                     "allowed: a directory path")


def file_stamp(paths) -> tuple:
    """(path, inode, mtime ns, size, content digest of a small metadata file) of each file,
    (path, None) for a missing one: a file replaced or rewritten, even within one clock
    tick of the file system, gets another stamp (metadata: .json files, read whole)."""
    out = []
    for p in paths:
        try:
            st = os.stat(p)
            digest = (hashlib.sha256(Path(p).read_bytes()).hexdigest()
                      if str(p).endswith(".json") else None)
            out.append((str(p), st.st_ino, st.st_mtime_ns, st.st_size, digest))
        except OSError:
            out.append((str(p), None))
    return tuple(out)


def _reusable(bare: dict) -> bool:
    """The target declares its objects immutable after construction (``reusable``: True,
    or a predicate of the node), so one object may serve every job with this node."""
    if bare.get("_partial_") or not isinstance(bare.get("_target_"), str):
        return False
    try:
        flag = getattr(get_object(bare["_target_"]), "reusable", False)
    except Exception:  # an unknown target: instantiate reports it
        return False
    return bool(flag(bare)) if callable(flag) else flag is True


def build_node(node: DictConfig, hints: Optional[Mapping[str, Any]] = None, **kwargs):
    """Instantiate a component node by its _target_, without its presentation metadata
    (``display``: labels and colours for the report); lists become plain lists.

    ``hints``: runtime arguments that change how an object is built, never what it is (a
    KNODE's ``together``), passed where the target takes them; unlike ``kwargs`` they leave
    the object reusable (they are in no reuse key).

    A target that declares itself ``reusable`` (immutable objects: vehicles, trajectories,
    stateless plants, loaded models) is built once per process and resolved node (and
    model cache): a sweep worker's next job with the same node gets the same object, as
    long as the files it was read from (its ``source_files``) are unchanged."""
    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)
    bare = {k: v for k, v in node.items() if k not in METADATA_KEYS}
    kwargs = {**_taken(bare, hints or {}), **kwargs}
    if set(kwargs) - set(hints or {}) or not _reusable(bare):
        return instantiate(bare, _convert_="all", **kwargs)
    key = json.dumps(bare, sort_keys=True, default=repr) + f"|{cache_root()}"
    hit = _REUSED.get(key)
    if hit is not None and file_stamp(getattr(hit[0], "source_files", ())) == hit[1]:
        _REUSED.move_to_end(key)
        return hit[0]
    obj = instantiate(bare, _convert_="all", **kwargs)
    _REUSED[key] = (obj, file_stamp(getattr(obj, "source_files", ())))
    while len(_REUSED) > REUSE_SIZE:
        _REUSED.popitem(last=False)
    return obj


def _taken(bare: dict, hints: Mapping[str, Any]) -> dict:
    """The hints that ``bare``'s target takes as parameters."""
    if not hints or not isinstance(bare.get("_target_"), str):
        return {}
    try:
        params = inspect.signature(get_object(bare["_target_"])).parameters
    except Exception:  # an unknown target: instantiate reports it
        return {}
    return {k: v for k, v in hints.items() if k in params}


def build(cfg: DictConfig, key: str, **kwargs):
    """Instantiate cfg[key] (see :func:`build_node`); inside a job (``frozen_job``) from the
    job's config resolved once, not resolved again per component (~3-5 ms each)."""
    return build_node(resolved_node(cfg, key), **kwargs)


def build_model(cfg: DictConfig):
    """Instantiate cfg.model; a KNODE that has to be trained trains with the seeds of
    ``cfg.train_together`` as one ensemble (each its own cache entry, each equal to its lone
    training), so a study's later jobs of those seeds find their models built."""
    together = cfg.get("train_together")
    hints = {"together": [int(s) for s in together]} if together else None
    return build(cfg, "model", hints=hints)


def prepare(cfg: DictConfig) -> None:
    """Validate values before any work (raises ConfigError with a one-line message)."""
    validate(cfg)
