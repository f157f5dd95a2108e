"""Structured configs generated from the runtime signatures (one declaration per setting).

``builds("pkg.mod.Class")`` returns a dataclass with ``_target_`` and one field per
parameter of the class's constructor (or the function), typed from its annotations and with
its default, so the YAML/CLI and the Python API cannot disagree on a default. Parameters
that are passed at run time (the MPC's model) are excluded; interpolated defaults (a plant's
``vehicle: ${vehicle}``) and extra keys (``_partial_``, ``display``) are given explicitly.

The target is looked up by its dotted name (as Hydra's instantiate does), so this leaf
module imports nothing from the layers above it.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import inspect
import typing
from typing import Any, Dict, List, Optional, Sequence

from hydra.utils import get_object
from omegaconf import MISSING

_SCALARS = (bool, int, float, str)


def _omega_type(hint: Any) -> Any:
    """An annotation OmegaConf can enforce: scalars, Optional[...], List[...], Dict; else Any."""
    if hint in _SCALARS:
        return hint
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Union and len(args) == 2 and type(None) in args:
        inner = _omega_type(next(a for a in args if a is not type(None)))
        return Any if inner is Any else Optional[inner]
    if origin in (list, tuple, collections.abc.Sequence):
        item = args[0] if args and args[0] in _SCALARS else Any
        return List[item]  # type: ignore[valid-type]
    if hint is dict or origin in (dict, collections.abc.Mapping):
        return Dict[str, Any]
    return Any


def _field(default: Any) -> dataclasses.Field:
    if isinstance(default, (list, tuple)):
        value = list(default)
        return dataclasses.field(default_factory=lambda: list(value))
    if isinstance(default, dict):
        value = dict(default)
        return dataclasses.field(default_factory=lambda: dict(value))
    if isinstance(default, type) and dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=default)
    return dataclasses.field(default=default)


def signature_defaults(target: Any) -> dict[str, Any]:
    """{parameter: default or MISSING} of a class's constructor or a function (no *args).
    A constructor that takes ``**kwargs`` passes them on to its base class's (e.g. a path
    family's own keys beside PathReference's), so a class's parameters are its own followed
    by those of the next ``__init__`` up its MRO."""
    sig = inspect.signature(target)
    own = {name: (MISSING if p.default is inspect.Parameter.empty else p.default)
           for name, p in sig.parameters.items()
           if p.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)}
    passes_on = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values())
    if inspect.isclass(target) and passes_on:
        owner = next((c for c in target.__mro__ if "__init__" in vars(c)), None)
        base = next((c for c in target.__mro__[target.__mro__.index(owner) + 1:]
                     if "__init__" in vars(c) and c is not object), None) if owner else None
        if base is not None:
            return {**own, **{k: v for k, v in signature_defaults(base).items()
                              if k not in own}}
    return own


def _hints(target: Any) -> dict[str, Any]:
    fn = target.__init__ if inspect.isclass(target) else target
    try:
        return typing.get_type_hints(fn)
    except Exception:  # names only imported for type checking
        return {}


def budgeted(key: str, default: Any) -> str:
    """The interpolation ``${oc.select:key,default}``: the top-level ``key`` where a run sets
    it (``+key=value``), else ``default``; resolved, it is the plain value, so a config hash
    does not change while ``key`` is unset."""
    return f"${{oc.select:{key},{default}}}"


def builds(target: str, exclude: Sequence[str] = (), **given: tuple[Any, Any]) -> type:
    """Dataclass schema of ``target``'s signature; ``given``: name -> (type, default) for
    parameters with another config default (an interpolation) and for extra keys."""
    obj = get_object(target)
    hints = _hints(obj)
    fields: list[tuple[str, Any, dataclasses.Field]] = [
        ("_target_", str, dataclasses.field(default=target))]
    params = signature_defaults(obj)
    for name, default in params.items():
        if name in exclude:
            continue
        typ, default = given.get(name, (_omega_type(hints.get(name, Any)), default))
        fields.append((name, typ, _field(default)))
    for name, (typ, default) in given.items():
        if name not in params:
            fields.append((name, typ, _field(default)))
    return dataclasses.make_dataclass(f"{obj.__name__}Conf", fields)


def make_importable(namespace: dict[str, Any], module: str) -> None:
    """Make the schemas :func:`builds` generated in ``module`` (``namespace``: its globals)
    importable under their own names, so that pickle and cloudpickle send them by reference.

    A generated class lives in no module; cloudpickle then sends it by value, and when a
    sweep's results come back to the launching process it re-applies the sender's copy to
    the original class: its dataclass fields then hold another ``dataclasses.MISSING``, and
    registering the schemas again in that process (the pipeline's next study) fails.
    """
    for value in list(namespace.values()):
        if isinstance(value, type) and dataclasses.is_dataclass(value) \
                and value.__module__ == "types":
            owner = namespace.setdefault(value.__qualname__, value)
            if owner is not value:
                raise ValueError(f"two generated schemas are named {value.__qualname__} in "
                                 f"{module}")
            value.__module__ = module
