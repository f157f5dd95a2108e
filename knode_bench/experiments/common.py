"""Pieces every task shares: the output directory, component instantiation, progress."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Optional

from hydra.utils import instantiate
from omegaconf import DictConfig

from knode_bench.config.validation import validate


def output_dir(cfg: DictConfig) -> Path:
    """cfg.output_dir if set (tests), else Hydra's run directory (job.chdir=False)."""
    if cfg.get("output_dir"):
        return Path(cfg.output_dir)
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        return Path(HydraConfig.get().runtime.output_dir)
    raise ValueError("output_dir is not set and no Hydra run directory exists; "
                     "allowed: a directory path")


def build(cfg: DictConfig, key: str, **kwargs):
    """Instantiate cfg[key] (by its _target_); lists become plain lists."""
    return instantiate(cfg[key], _convert_="all", **kwargs)


def prepare(cfg: DictConfig) -> None:
    """Validate values before any work (raises ConfigError with a one-line message)."""
    validate(cfg)


class Progress:
    """A single self-overwriting progress line on stderr, at most every 0.5 s."""

    def __init__(self, label: str, enabled: bool = True) -> None:
        self.label, self.enabled, self._last = label, enabled, 0.0

    def __call__(self, done: int, total: int, extra: Optional[str] = None) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self._last < 0.5 and done < total):
            return
        self._last = now
        tail = f" {extra}" if extra else ""
        end = "\n" if done >= total else ""
        print(f"\r[{self.label}] {done}/{total} ({100 * done / total:.0f}%){tail}",
              end=end, file=sys.stderr, flush=True)
