"""OmegaConf resolvers the configs use, registered with the schemas (register_configs)."""

from __future__ import annotations

from typing import Any

from omegaconf import OmegaConf


def mod(value: Any, modulus: Any) -> int:
    """``${mod:a,b}``: a mod b, for integers (e.g. the physical analog's model seed cycling
    through its three trained models as the run seed counts up)."""
    return int(value) % int(modulus)


def register_resolvers() -> None:
    """Register every resolver once per process (idempotent)."""
    if not OmegaConf.has_resolver("mod"):
        OmegaConf.register_new_resolver("mod", mod)
