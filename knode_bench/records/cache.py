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
from typing import Any

from omegaconf import DictConfig, OmegaConf


def cache_root() -> Path:
    return Path(os.environ.get("KNODE_BENCH_CACHE") or Path.home() / ".cache" / "knode_bench")


def spec_hash(spec: Any, salt: str = "") -> str:
    """sha256 (16 hex digits) of a config node or plain data, resolved, as sorted JSON."""
    if isinstance(spec, DictConfig):
        spec = OmegaConf.to_container(spec, resolve=True)
    blob = json.dumps(spec, sort_keys=True, default=str).encode() + salt.encode()
    return hashlib.sha256(blob).hexdigest()[:16]
