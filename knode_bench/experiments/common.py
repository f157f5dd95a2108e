"""Pieces every task shares: the output directory and component instantiation."""

from __future__ import annotations

from pathlib import Path

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from knode_bench.config.validation import validate
from knode_bench.records.cache import METADATA_KEYS


def output_dir(cfg: DictConfig) -> Path:
    """cfg.output_dir if set (tests), else Hydra's run directory (job.chdir=False)."""
    if cfg.get("output_dir"):
        return Path(cfg.output_dir)
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        return Path(HydraConfig.get().runtime.output_dir)
    raise ValueError("output_dir is not set and no Hydra run directory exists; "
                     "allowed: a directory path")


def build_node(node: DictConfig, **kwargs):
    """Instantiate a component node by its _target_, without its presentation metadata
    (``display``: labels and colours for the report); lists become plain lists."""
    if isinstance(node, DictConfig):
        node = OmegaConf.to_container(node, resolve=True)
    bare = {k: v for k, v in node.items() if k not in METADATA_KEYS}
    return instantiate(bare, _convert_="all", **kwargs)


def build(cfg: DictConfig, key: str, **kwargs):
    """Instantiate cfg[key] (see :func:`build_node`)."""
    return build_node(cfg[key], **kwargs)


def prepare(cfg: DictConfig) -> None:
    """Validate values before any work (raises ConfigError with a one-line message)."""
    validate(cfg)
