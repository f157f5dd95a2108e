"""Content-addressed artefact cache (datasets, trained models, compiled code).

Everything lives under ``$KNODE_BENCH_CACHE`` (default ``~/.cache/knode_bench``), keyed by
the hash of the resolved config that produced it, so a rebuilt artefact is identical to the
cached one and a changed config never reuses a stale file.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
from omegaconf import DictConfig, ListConfig, OmegaConf


def cache_root() -> Path:
    return Path(os.environ.get("KNODE_BENCH_CACHE") or Path.home() / ".cache" / "knode_bench")


# Presentation metadata: a component's ``display`` block (label, colour) and a study's
# ``meta`` block (title, report section) travel into the records but change no result, so no
# content hash (job, model, dataset) sees them: renaming a label never re-runs a job.
METADATA_KEYS = ("display", "meta")


def strip_metadata(node: Any) -> Any:
    """node (plain dicts/lists) without METADATA_KEYS at any depth."""
    if isinstance(node, dict):
        return {k: strip_metadata(v) for k, v in node.items() if k not in METADATA_KEYS}
    if isinstance(node, list):
        return [strip_metadata(v) for v in node]
    return node


def spec_hash(spec: Any, salt: str = "") -> str:
    """sha256 (16 hex digits) of a config node or plain data, resolved, as sorted JSON,
    without presentation metadata (METADATA_KEYS)."""
    if isinstance(spec, (DictConfig, ListConfig)):
        spec = OmegaConf.to_container(spec, resolve=True)
    spec = strip_metadata(spec)
    blob = json.dumps(spec, sort_keys=True, default=str).encode() + salt.encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def cached_arrays(kind: str, spec: Any, make: Callable[[], dict[str, np.ndarray]]
                  ) -> dict[str, np.ndarray]:
    """The arrays ``make()`` returns for ``spec``, kept in ``<cache>/<kind>/<hash>.npz``.

    ``spec`` (plain data) must name everything the arrays depend on, code included (e.g.
    a source hash). The first caller makes and writes them (atomically, with the spec as
    JSON beside them); concurrent callers wait on the entry's lock and load them."""
    from knode_bench.records.locks import exclusive

    path = cache_root() / kind / f"{spec_hash(spec, salt=kind)}.npz"

    def load() -> Optional[dict[str, np.ndarray]]:
        try:
            with np.load(path, allow_pickle=False) as npz:
                return {k: npz[k] for k in npz.files}
        except OSError:
            return None

    found = load()
    if found is not None:
        return found
    with exclusive(path):
        found = load()
        if found is not None:
            return found
        arrays = {k: np.asarray(v) for k, v in make().items()}
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
        np.savez(tmp, **arrays)
        path.with_suffix(".json").write_text(json.dumps(strip_metadata(spec), indent=1,
                                                        sort_keys=True, default=str))
        os.replace(tmp, path)
        return arrays
