"""Value rules that each component declares beside itself (a leaf: imports no upper layer).

A component (class or function named by a ``_target_``, or a data ``generator``) carries
its rules as ``__config_checks__``, a mapping from a key of its config node (dotted for
nested keys, e.g. ``architecture.hidden``) to a :class:`Rule`; :func:`declare` sets it::

    @declare(mass=positive("kg"), rotor_speed_max=positive("rad/s"))
    @dataclass(frozen=True)
    class VehicleParams: ...

``config.validation`` applies the rules of every component of a composed config before any
work (one line per failure); :func:`enforce` applies the same rules in a constructor, so a
value is declared valid or invalid in exactly one place. A component may also define
``__config_cross__(node) -> str | None`` for rules that relate several of its keys; it
returns the one-line message (without ``error:``) of the first violation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Optional

from hydra.utils import get_object
from omegaconf import DictConfig, ListConfig, OmegaConf


class ConfigError(ValueError):
    """A bad configuration value; its message is one line naming the key and what is allowed."""


@dataclass(frozen=True)
class Rule:
    """A test on one value and the words for what it allows (shown after 'allowed: ')."""

    test: Callable[[Any], bool]
    allowed: str

    def __call__(self, value: Any) -> bool:
        try:
            return bool(self.test(value))
        except (TypeError, ValueError):
            return False


def is_number(v: Any) -> bool:
    """A finite int or float (bool excluded)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _unit(unit: str) -> str:
    return f" ({unit})" if unit else ""


def number(unit: str = "") -> Rule:
    return Rule(is_number, f"a finite number{_unit(unit)}")


def positive(unit: str = "") -> Rule:
    return Rule(lambda v: is_number(v) and v > 0, f"a number > 0{_unit(unit)}")


def non_negative(unit: str = "") -> Rule:
    return Rule(lambda v: is_number(v) and v >= 0, f"a number >= 0{_unit(unit)}")


def in_range(lo: float, hi: float, unit: str = "", lo_open: bool = False,
             hi_open: bool = False) -> Rule:
    """lo <= v <= hi (or < with the open flags)."""
    def test(v: Any) -> bool:
        return (is_number(v) and (v > lo if lo_open else v >= lo)
                and (v < hi if hi_open else v <= hi))

    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    return Rule(test, f"a number in {left}{lo:g}, {hi:g}{right}{_unit(unit)}")


MAX_FLIGHT_S = 3600.0  # s of simulated flight: a longer one is a typo (hours of compute)


def flight_duration() -> Rule:
    """A simulated flight's length: in (0, MAX_FLIGHT_S] s (tasks and data specs alike)."""
    return in_range(0, MAX_FLIGHT_S, "s", lo_open=True)


def integer(minimum: int = 0) -> Rule:
    return Rule(lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= minimum,
                f"an integer >= {minimum}")


def boolean() -> Rule:
    return Rule(lambda v: isinstance(v, bool), "true or false")


def one_of(*values: Any) -> Rule:
    return Rule(lambda v: v in values, ", ".join(map(str, values)))


def optional(rule: Rule) -> Rule:
    return Rule(lambda v: v is None or rule(v), f"null or {rule.allowed}")


def list_of(rule: Rule, length: Optional[int] = None, min_length: int = 0) -> Rule:
    """A list whose items all pass ``rule`` (of exactly ``length`` items, if given)."""
    def test(v: Any) -> bool:
        items = list(v) if isinstance(v, (list, tuple, ListConfig)) else None
        if items is None or len(items) < min_length:
            return False
        return (length is None or len(items) == length) and all(rule(i) for i in items)

    size = (f"{length} " if length is not None
            else f"at least {min_length} " if min_length else "")
    return Rule(test, f"a list of {size}items, each {rule.allowed}")


def declare(**rules: Rule) -> Callable:
    """Attach rules to a class or function (a subclass inherits and may extend them)."""
    def attach(obj: Any) -> Any:
        inherited = dict(getattr(obj, "__config_checks__", {}))
        obj.__config_checks__ = {**inherited, **rules}
        return obj

    return attach


MISSING_VALUE = "???"  # a mandatory value not set, in a resolved config (OmegaConf's mark)


def rules_of(obj: Any) -> Mapping[str, Rule]:
    return getattr(obj, "__config_checks__", {})


def _get(node: Any, key: str) -> tuple[bool, Any]:
    """(present, value) of a dotted key in a mapping, a DictConfig or an object."""
    value = node
    for part in key.split("."):
        if isinstance(value, DictConfig):
            if part not in value.keys():
                return False, None
            if OmegaConf.is_missing(value, part):
                raise ConfigError(f"{key} is not set")
            value = value[part]
        elif isinstance(value, Mapping):
            if part not in value:
                return False, None
            value = value[part]
            if isinstance(value, str) and value == MISSING_VALUE:  # resolved: not set
                raise ConfigError(f"{key} is not set")
        elif hasattr(value, part):
            value = getattr(value, part)
        else:
            return False, None
    if isinstance(value, (DictConfig, ListConfig)):
        value = OmegaConf.to_container(value, resolve=True)
    return True, value


def field_value(node: Any, key: str) -> Any:
    """The value of a (dotted) key of a config node, mapping or object; None if absent."""
    try:
        return _get(node, key)[1]
    except ConfigError:
        return None


def _show(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return str(value)


def check_node(node: Any, rules: Mapping[str, Rule], prefix: str = "",
               skip: Iterable[str] = ()) -> None:
    """Raise ConfigError (one line, key with ``prefix``) for the first rule that fails."""
    skipped = set(skip)
    for key, rule in rules.items():
        if key in skipped:
            continue
        full = f"{prefix}.{key}" if prefix else key
        try:
            present, value = _get(node, key)
        except ConfigError:
            raise ConfigError(f"{full} is not set; allowed: {rule.allowed}") from None
        if present and not rule(value):
            raise ConfigError(f"{full}={_show(value)} is invalid; allowed: {rule.allowed}")


def enforce(obj: Any, prefix: str, cls: Any = None) -> None:
    """Apply the declared rules (and cross rule) of ``cls`` (default type(obj)) to obj's
    attributes; raises ValueError with the same one-line message validation gives."""
    cls = cls or type(obj)
    check_node(obj, rules_of(cls), prefix)
    cross = getattr(cls, "__config_cross__", None)
    message = cross(obj) if cross is not None else None
    if message:
        raise ConfigError(f"{prefix}.{message}" if prefix else message)


def is_multiple(a: float, b: float, tol: float = 1e-9) -> bool:
    """a is a whole multiple (>= 1) of b."""
    ratio = a / b
    return round(ratio) >= 1 and abs(ratio - round(ratio)) <= tol * max(1.0, ratio)


SIMULATED_PLANT = "knode_bench.plants.sim.SimulatedPlant"


def event_rule(cfg: DictConfig) -> Optional[str]:
    """An in-flight event (conf/event/) changes a simulated plant during a closed-loop flight,
    at a control step inside the flight."""
    target = OmegaConf.select(cfg, "event._target_")
    if not target:
        return None
    name = getattr(get_object(target), "name", target)
    if cfg.get("task") != "closed_loop":
        return (f"event={name} is invalid for task={cfg.get('task')}; allowed: null (events "
                "happen in tasks.closed_loop flights)")
    plant = OmegaConf.select(cfg, "plant._target_")
    if plant != SIMULATED_PLANT:
        return (f"event={name} is invalid with plant={OmegaConf.select(cfg, 'plant.name')}; "
                "allowed: a simulated plant (plant=sim_drag, sim_nodrag)")
    time, mpc_dt, duration = (OmegaConf.select(cfg, key) for key in ("event.time", "mpc.dt",
                                                                     "duration"))
    if (isinstance(time, (int, float)) and mpc_dt and duration
            and not (is_multiple(time, mpc_dt) and time < duration)):
        return (f"event.time={time} is invalid; allowed: a multiple of mpc.dt={mpc_dt} "
                f"below duration={duration} (s)")
    return None
