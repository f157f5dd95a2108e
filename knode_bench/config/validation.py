"""Value checks on a composed config, run before any work; each failure is one line."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from omegaconf import DictConfig, OmegaConf


class ConfigError(ValueError):
    """A bad configuration value; its message is one line naming the key and what is allowed."""


@dataclass(frozen=True)
class Check:
    key: str
    ok: Callable[[Any], bool]
    allowed: str


def _positive(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0


def _int_at_least_1(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 1


CHECKS: tuple[Check, ...] = (
    Check("radius", _positive, "a number > 0 (m)"),
    Check("speed", _positive, "a number > 0 (m/s)"),
    Check("duration", _positive, "a number > 0 (s)"),
    Check("dtw_dt", _positive, "a number > 0 (s)"),
    Check("mpc.horizon", _int_at_least_1, "an integer >= 1"),
    Check("mpc.dt", _positive, "a number > 0 (s)"),
    Check("plant.sample_dt", _positive, "a number > 0 (s)"),
    Check("traj.height", lambda v: isinstance(v, (int, float)), "a number (m)"),
    Check("traj.ramp_time", lambda v: isinstance(v, (int, float)) and v >= 0, "a number >= 0 (s)"),
)


def validate(cfg: DictConfig) -> None:
    """Raise ConfigError for the first check that fails (keys absent from cfg are skipped)."""
    for check in CHECKS:
        try:
            value = OmegaConf.select(cfg, check.key, throw_on_missing=True)
        except Exception as exc:  # missing mandatory value
            raise ConfigError(f"{check.key} is not set; allowed: {check.allowed}") from exc
        if value is None and OmegaConf.select(cfg, check.key.split(".")[0]) is None:
            continue
        if not check.ok(value):
            raise ConfigError(f"{check.key}={value} is invalid; allowed: {check.allowed}")
    mpc_dt = OmegaConf.select(cfg, "mpc.dt")
    sample_dt = OmegaConf.select(cfg, "plant.sample_dt")
    if mpc_dt and sample_dt:
        ratio = mpc_dt / sample_dt
        if abs(ratio - round(ratio)) > 1e-9:
            raise ConfigError(f"mpc.dt={mpc_dt} is invalid; allowed: a multiple of "
                              f"plant.sample_dt={sample_dt}")
