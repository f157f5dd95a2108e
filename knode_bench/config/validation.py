"""Value checks on a composed config, run before any work; each failure is one line."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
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


def _model_file(v: Any) -> bool:
    if v is None:
        return True
    stem = Path(str(v))
    stem = stem.with_suffix("") if stem.suffix in (".npz", ".json") else stem
    return stem.with_suffix(".npz").exists() and stem.with_suffix(".json").exists()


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
    Check("window", lambda v: v is None or _positive(v), "a number > 0 (s) or null"),
    Check("model.n_points", _int_at_least_1, "an integer >= 1"),
    Check("model.training.epochs", _int_at_least_1, "an integer >= 1"),
    Check("model.checkpoint", _model_file, "null or an existing model file (.npz + .json "
          "written by tasks.train)"),
    Check("model.data_fraction", lambda v: _positive(v) and v <= 1, "a number in (0, 1]"),
    Check("mocap.rate_hz", _positive, "a number > 0 (Hz)"),
    Check("mocap.latency_frames", lambda v: isinstance(v, int) and v >= 0, "an integer >= 0"),
    Check("mocap.pos_noise_std", lambda v: isinstance(v, (int, float)) and v >= 0,
          "a number >= 0 (m)"),
    Check("plant.inner_rate_hz", _positive, "a number > 0 (Hz)"),
    Check("plant.flights", lambda v: len(v) > 0, "a list of {path, split} flight logs "
          "(split: train, val or test)"),
)


def _present(cfg: DictConfig, key: str) -> bool:
    parent, _, leaf = key.rpartition(".")
    node = OmegaConf.select(cfg, parent) if parent else cfg
    return isinstance(node, DictConfig) and leaf in node and node[leaf] is not None


def validate(cfg: DictConfig) -> None:
    """Raise ConfigError for the first check that fails (keys absent from cfg are skipped)."""
    for check in CHECKS:
        try:
            value = OmegaConf.select(cfg, check.key, throw_on_missing=True)
        except Exception as exc:  # missing mandatory value
            raise ConfigError(f"{check.key} is not set; allowed: {check.allowed}") from exc
        if value is None and (check.key in ("window", "model.checkpoint")
                              or not _present(cfg, check.key)):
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
    _check_cascade_rates(cfg)
    _check_recorded_flights(cfg)


def _check_cascade_rates(cfg: DictConfig) -> None:
    """The cascade runs one MPC solve per mocap frame and whole inner periods per frame."""
    rate = OmegaConf.select(cfg, "mocap.rate_hz", default=None)
    if not rate:
        return
    inner = OmegaConf.select(cfg, "plant.inner_rate_hz", default=None)
    if inner and abs(inner / rate - round(inner / rate)) > 1e-6:
        raise ConfigError(f"plant.inner_rate_hz={inner} is invalid; allowed: a multiple of "
                          f"mocap.rate_hz={rate}")
    dt = OmegaConf.select(cfg, "mpc.dt", default=None)
    if dt and abs(dt - 1.0 / rate) > 1e-6:
        raise ConfigError(f"mpc.dt={dt} is invalid; allowed: 1/mocap.rate_hz = {1.0 / rate:.6g}"
                          " s (one MPC solve per mocap frame)")


def _check_recorded_flights(cfg: DictConfig) -> None:
    """plant=recorded: every listed log exists and has a known split (before any work)."""
    flights = OmegaConf.select(cfg, "plant.flights", default=None)
    if flights is None or OmegaConf.is_missing(cfg.plant, "flights"):
        return
    from knode_bench.cascade.recorded import SPLITS

    for i, f in enumerate(flights):
        if f.get("split") not in SPLITS:
            raise ConfigError(f"plant.flights[{i}].split={f.get('split')} is invalid; allowed: "
                              f"{', '.join(SPLITS)}")
        if not Path(str(f.get("path"))).exists():
            raise ConfigError(f"plant.flights[{i}].path={f.get('path')} does not exist; allowed:"
                              " a flight log (parquet, schema in knode_bench/cascade/logs.py)")
