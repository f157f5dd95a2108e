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
from knode_bench.config.checks import MISSING_VALUE, ConfigError, check_node, rules_of
from knode_bench.config.resolved import resolved

__all__ = ["ConfigError", "validate", "plant_options"]


def _resolve(dotted: str, key: str) -> Any:
    try:
        return get_object(dotted)
    except Exception as exc:  # ImportError, AttributeError, Hydra's wrapped errors
        raise ConfigError(f"{key}={dotted} is invalid; allowed: an importable class or "
                          f"function ({type(exc).__name__})") from None


def _walk(node: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    """(dotted key, value) of every node and leaf below ``node``, a resolved config (plain
    dicts and lists; a mandatory value that is not set is '???')."""
    if isinstance(node, dict):
        items = [(f"{path}.{k}" if path else str(k), v) for k, v in node.items()]
    elif isinstance(node, list):
        items = [(f"{path}[{i}]", v) for i, v in enumerate(node)]
    else:
        return
    for full, value in items:
        yield full, value
        yield from _walk(value, full)


def _finite(tree: dict) -> None:
    for key, value in _walk(tree):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{key}={value} is invalid; allowed: a finite number")


def _components(tree: dict) -> Iterator[tuple[str, dict, Any]]:
    """(key, node, target) of every node with a _target_ or a data generator."""
    nodes = [("", tree)] + [(k, v) for k, v in _walk(tree) if isinstance(v, dict)]
    for key, node in nodes:
        for field in ("_target_", "generator"):
            if isinstance(node.get(field), str) and node[field] != MISSING_VALUE:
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


def _plant_option(cfg: DictConfig, node: dict) -> str:
    return str(node.get("name") or OmegaConf.select(cfg, "plant.name") or node.get("_target_"))


def _check_plant(cfg: DictConfig, plant: Any, interfaces: Sequence[str], who: str) -> None:
    if not isinstance(plant, dict) or not isinstance(plant.get("_target_"), str):
        return
    iface = getattr(_resolve(plant["_target_"], "plant._target_"), "interface", "")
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
    tree = resolved(cfg)
    _finite(tree)
    if schema is not None:
        if schema.plant_interfaces and "plant" in tree:  # before the plant's own values
            _check_plant(cfg, tree["plant"], schema.plant_interfaces, f"tasks.{cfg.task}")
    for key, node, target in _components(tree):
        needs = getattr(target, "plant_interfaces", None)
        if needs and "plant" in node:  # a data generator: the plant it collects data from
            _check_plant(cfg, node["plant"], needs, f"the training data ({key or 'data'})")
        only = getattr(target, "tasks", None)  # a component only some tasks can use
        if only and schema is not None and str(cfg.get("task")) not in only:
            raise ConfigError(f"{key}={node.get('name', target.__name__)} is invalid for "
                              f"tasks.{cfg.task}; allowed: a {key} this task can use "
                              f"({node.get('name')} is for tasks.{', tasks.'.join(only)} only)")
        check_node(node, rules_of(target), key)
        cross = getattr(target, "__config_cross__", None)
        message = cross(node) if cross is not None else None
        if message:
            raise ConfigError(f"{key}.{message}" if key else message)
    message = (_motor_rule(tree) or _layout_rule(cfg, tree)
               or ((_recipe_rule(cfg) or schema.cross(cfg)) if schema is not None else None))
    if message:
        raise ConfigError(message)


def _recipe_rule(cfg: DictConfig) -> str | None:
    """paper_recipe (a gap-analysis level's change to the paper's recipe) names only keys
    the recipe reads (schema.PAPER_RECIPE_KEYS)."""
    from knode_bench.config.schema import PAPER_RECIPE_KEYS

    recipe = cfg.get("paper_recipe")
    unknown = sorted(set(recipe.keys()) - set(PAPER_RECIPE_KEYS)) if recipe is not None else []
    if unknown:
        return (f"paper_recipe.{unknown[0]}={recipe[unknown[0]]} is invalid; allowed: "
                f"{', '.join(PAPER_RECIPE_KEYS)}")
    return None


def _target(node: Any) -> Any:
    """The object a node's _target_ names, or None (no node, no target, not importable)."""
    if not isinstance(node, dict) or not isinstance(node.get("_target_"), str):
        return None
    try:
        return _resolve(node["_target_"], "_target_")
    except Exception:  # an unknown target: its own check reports it
        return None


def _model_states(node: Any) -> int:
    """The state size of the model a model node builds: its target's ``layout`` (a class),
    else that of its physics part (``base``) or of the model it refines (``offline``); 12
    (the quadrotor) when none says."""
    for part in (node, (node or {}).get("base"), (node or {}).get("offline")):
        lay = getattr(_target(part), "layout", None)
        if lay is not None and hasattr(lay, "nx"):
            return int(lay.nx)
    return 12


def _layout_rule(cfg: DictConfig, tree: dict) -> str | None:
    """tasks.closed_loop and tasks.open_loop fly the 12-state MPC: a model of another state
    (the cascade's translational ones) is refused in one line, not deep in the OCP."""
    model = tree.get("model")
    if str(cfg.get("task")) not in ("closed_loop", "open_loop") or not isinstance(model, dict):
        return None
    n = _model_states(model)
    if n == 12:
        return None
    name = model.get("name") or getattr(_target(model), "__name__", "?")
    return (f"model={name} is invalid for tasks.{cfg.task} ({n} states: a cascade model); "
            "allowed: a 12-state model (nominal, knode, knode_paper, gp, ...)")


def _motor_rule(tree: dict) -> str | None:
    """A motor model in the MPC (mpc/motor=first_order) needs the 12-state rigid body it
    augments, the MPC's own rotor-speed inputs (not the cascade's acceleration commands)
    and a model that can fly without the compiled residual kernel (``takes_motor``)."""
    mpc = tree.get("mpc")
    motor = mpc.get("motor") if isinstance(mpc, dict) else None
    if not getattr(_target(motor), "is_motor_model", False):
        return None
    model = tree.get("model")
    name = (model or {}).get("name") or getattr(_target(model), "__name__", "?")
    if mpc.get("actuation") is not None:
        return ("mpc/motor=first_order is invalid with the cascade's MPC (a translational "
                "model, acceleration commands); allowed: mpc/motor=none")
    if _model_states(model) != 12:
        return (f"mpc/motor=first_order is invalid for model={name} (not the 12-state rigid "
                "body); allowed: mpc/motor=none")
    if getattr(_target(model), "takes_motor", True) is False:
        return (f"mpc/motor=first_order is invalid for model={name} (it refines its compiled "
                "residual in flight); allowed: mpc/motor=none")
    return None
