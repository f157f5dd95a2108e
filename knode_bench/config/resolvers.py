"""OmegaConf resolvers the configs use, registered with the schemas (register_configs)."""

from __future__ import annotations

from typing import Any

from omegaconf import OmegaConf


def mod(value: Any, modulus: Any) -> int:
    """``${mod:a,b}``: a mod b, for integers (e.g. the physical analog's model seed cycling
    through its three trained models as the run seed counts up)."""
    return int(value) % int(modulus)


def dirname(value: Any) -> str:
    """``${dirname:${hydra.job.override_dirname}}``: a job's directory name with the "/" of
    a config-group override (``mpc/motor=first_order``) written "." (``mpc.motor=...``), so
    that every job of a study is one directory under it (sweeper.job_dirname agrees)."""
    return str(value).replace("/", ".")


def register_resolvers() -> None:
    """Register every resolver once per process (idempotent)."""
    if not OmegaConf.has_resolver("mod"):
        OmegaConf.register_new_resolver("mod", mod)
    if not OmegaConf.has_resolver("dirname"):
        OmegaConf.register_new_resolver("dirname", dirname)
