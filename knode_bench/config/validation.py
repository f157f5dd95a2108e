"""One pass of value checks over a composed config, before any work; each failure is one line.

What is checked, and where each rule is declared:
* every number anywhere in the config is finite (here);
* the task's own keys (radius, speed, duration, ...) by the rules on its schema class
  (``config.schema``, ``TaskConf.rules`` and subclasses), and its cross-key rules;
* every component, i.e. every node with a ``_target_`` (or a data spec's ``generator``), by
  the rules its class or function declares beside itself (``config.checks.declare``);
* the plant against what the task (or the data spec's generator) can fly: every plant class
  declares its ``interface`` (``plants.base``).
Components are looked up by their dotted name, as Hydra's instantiate would, so this module
imports nothing from the layers above it.
"""

from __future__ import annotations

import math
from typing import Any, Iterator, Optional, Sequence

from hydra.utils import get_object
from omegaconf import DictConfig, ListConfig, OmegaConf

from knode_bench.config import CONF_DIR
from knode_bench.config.checks import ConfigError, check_node, rules_of

__all__ = ["ConfigError", "validate", "plant_options"]


def _resolve(dotted: str, key: str) -> Any:
    try:
        return get_object(dotted)
    except Exception as exc:  # ImportError, AttributeError, Hydra's wrapped errors
        raise ConfigError(f"{key}={dotted} is invalid; allowed: an importable class or "
                          f"function ({type(exc).__name__})") from None


def _walk(node: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted key, value) of every node and leaf below ``node`` (interpolations resolved;
    a mandatory value that is not set is reported as '???')."""
    if isinstance(node, DictConfig):
        items = [(f"{path}.{k}" if path else str(k), node, k) for k in node.keys()]
    elif isinstance(node, ListConfig):
        items = [(f"{path}[{i}]", node, i) for i in range(len(node))]
    else:
        return
    for full, parent, key in items:
        if OmegaConf.is_missing(parent, key):
            yield full, "???"
            continue
        value = parent[key]
        yield full, value
        yield from _walk(value, full)


def _finite(cfg: DictConfig) -> None:
    for key, value in _walk(cfg):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{key}={value} is invalid; allowed: a finite number")


def _components(cfg: DictConfig) -> Iterator[tuple[str, DictConfig, Any]]:
    """(key, node, target) of every node with a _target_ or a data generator."""
    nodes = [("", cfg)] + [(k, v) for k, v in _walk(cfg) if isinstance(v, DictConfig)]
    for key, node in nodes:
        for field in ("_target_", "generator"):
            if field in node and isinstance(node.get(field), str):
                where = f"{key}.{field}" if key else field
                yield key, node, _resolve(node[field], where)


def plant_options(interfaces: Sequence[str]) -> list[str]:
    """The conf/plant options whose class implements one of ``interfaces``."""
    out = []
    for path in sorted((CONF_DIR / "plant").glob("*.yaml")):
        target = OmegaConf.load(path).get("_target_")
        if target is None:  # not a component
            continue
        try:
            iface = getattr(get_object(str(target)), "interface", "")
        except Exception:
            continue
        if iface in interfaces:
            out.append(path.stem)
    return out


def _plant_option(cfg: DictConfig, node: DictConfig) -> str:
    return str(node.get("name") or OmegaConf.select(cfg, "plant.name") or node.get("_target_"))


def _check_plant(cfg: DictConfig, plant: Optional[DictConfig], interfaces: Sequence[str],
                 who: str) -> None:
    if plant is None or not isinstance(plant, DictConfig) or "_target_" not in plant:
        return
    iface = getattr(_resolve(plant._target_, "plant._target_"), "interface", "")
    if iface not in interfaces:
        raise ConfigError(f"plant={_plant_option(cfg, plant)} is invalid for {who}; allowed: "
                          f"{', '.join(plant_options(interfaces)) or 'none'}")


def validate(cfg: DictConfig, task_rules: Any = None) -> None:
    """Raise ConfigError for the first failing check.

    ``task_rules``: the task's schema class (its ``rules``, ``cross`` and
    ``plant_interfaces``); default: looked up from cfg.task in config.schema.
    """
    from knode_bench.config.schema import TASK_SCHEMAS

    schema = task_rules or TASK_SCHEMAS.get(str(cfg.get("task")))
    if schema is not None:
        check_node(cfg, schema.rules)
    _finite(cfg)
    if schema is not None:
        if schema.plant_interfaces and "plant" in cfg:  # before the plant's own values
            _check_plant(cfg, cfg.plant, schema.plant_interfaces, f"tasks.{cfg.task}")
    for key, node, target in _components(cfg):
        needs = getattr(target, "plant_interfaces", None)
        if needs and "plant" in node:  # a data generator: the plant it collects data from
            _check_plant(cfg, node.plant, needs, f"the training data ({key or 'data'})")
        check_node(node, rules_of(target), key)
        cross = getattr(target, "__config_cross__", None)
        message = cross(node) if cross is not None else None
        if message:
            raise ConfigError(f"{key}.{message}" if key else message)
    message = schema.cross(cfg) if schema is not None else None
    if message:
        raise ConfigError(message)
