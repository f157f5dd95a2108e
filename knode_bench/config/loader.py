"""Hydra's config loader with the defaults tree composed once per process and sweep.

A sweep's jobs differ in a few overrides. Most of them only set values (``seed=1``,
``radius=4``); a few pick config groups (``model=gp``). Hydra composes every job from
scratch: it builds the defaults tree, loads and merges every YAML, then applies the value
overrides. That costs ~0.3-1 s a job here, more than a whole 20 s flight.

``MemoConfigLoader`` composes only once per *base*: the config name plus every override
that is not a plain value override (group choices, deletions, sweeps, ``hydra.*`` overrides
other than values of the nodes composition never reads: ``hydra.mode``, ``hydra.run.*``,
``hydra.sweep.*``, ``hydra.launcher.*``, ``hydra.sweeper.*``), and the job name Hydra
writes where the config names none. It keeps that composition in a per-process memo.
So the preflight's compositions (``hydra.compose``, no ``hydra.mode``) serve the launch's
(``load_sweep_config``, ``hydra.mode=MULTIRUN``): a study composes each base once, not twice.
``from_shell`` is not part of the base: it changes only the wording of Hydra's error for an
illegal sweep override, and a failed composition is never kept. For each job it takes a copy (an unpickling),
applies the value overrides with Hydra's own code (``ConfigLoaderImpl._apply_overrides_to_config``),
and then rewrites the fields Hydra derives from the override list (``hydra.overrides.task``
and ``hydra.overrides.hydra`` in their given order, and ``hydra.job.override_dirname``).
The result equals Hydra's own composition (tested on study grids, ``hydra`` node included).

Value overrides cannot change the defaults tree, because Hydra's defaults interpolate only
other defaults. So the defaults tree depends only on the base.

The memo is skipped, and Hydra composes as usual, when it cannot be shown safe:
``hydra.searchpath`` overrides (they change the repository), keys with a package (``@``) or a
group path (``/``), and keys that name a config group in the repository.

The skipping sweeper installs this loader into the Hydra context it hands its launcher.
So joblib, Ray and submitit workers all use it, each process with its own memo (launchers
pickle the context with every job, so the memo is kept by the process, not the instance).
"""

from __future__ import annotations

import copy
import pickle
from collections import OrderedDict
from typing import List, Optional

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override, OverrideType, ValueType
from hydra.core.utils import JobRuntime
from hydra.types import HydraContext, RunMode
from omegaconf import DictConfig, open_dict

from knode_bench.config.hydra_private import ConfigLoaderImpl, get_overrides_dirname

# base compositions kept per process (a study has one base per combination of group choices,
# up to a few dozen; one is ~30 kB pickled)
MEMO_SIZE = 64
# hydra.* value overrides that cannot change a composition but as values set after it (Hydra
# applies them after the defaults tree and the merge, as every value override)
HYDRA_VALUE_KEYS = ("hydra.mode", "hydra.run", "hydra.sweep", "hydra.launcher", "hydra.sweeper")
# {search path: {base: composed config}}; a cache of Hydra's own output, per process
_PROCESS_MEMO: "dict[tuple, OrderedDict[tuple, _Frozen]]" = {}


class _Frozen:
    """A composition kept for copying: its pickle, which unpickles to an equal tree (node
    types, flags and metadata; tested) in a third of a deep copy's time (~11 vs ~31 ms
    here); a deep copy where the config holds something that does not pickle."""

    def __init__(self, cfg: DictConfig) -> None:
        try:
            self.blob: Optional[bytes] = pickle.dumps(cfg, protocol=pickle.HIGHEST_PROTOCOL)
            self.cfg: Optional[DictConfig] = None
        except Exception:  # noqa: BLE001 - e.g. a lambda in a node: copy instead
            self.blob, self.cfg = None, cfg

    def copy(self) -> DictConfig:
        # an in-memory copy of this process's own composition: never a file, never received
        return pickle.loads(self.blob) if self.blob is not None else copy.deepcopy(self.cfg)


class MemoConfigLoader(ConfigLoaderImpl):
    """ConfigLoaderImpl that reuses the composition of a job's group choices (module doc)."""

    @property
    def _memo(self) -> "OrderedDict[tuple, _Frozen]":
        """This process's compositions for this loader's search path. Launchers pickle the
        loader with every job, so the memo lives in the process, not in the instance."""
        where = tuple((e.provider, e.path) for e in self.config_search_path.get_path())
        return _PROCESS_MEMO.setdefault(where, OrderedDict())

    def _is_value(self, override: Override) -> bool:
        if override.package is not None:
            return False
        if override.value_type != ValueType.ELEMENT or override.is_delete():
            return False
        if override.type not in (OverrideType.CHANGE, OverrideType.ADD):
            return False
        key = override.key_or_group
        if override.is_hydra_override() and not any(
                key == k or key.startswith(k + ".") for k in HYDRA_VALUE_KEYS):
            return False
        return "/" not in key and not self.repository.group_exists(key)

    def _load_configuration_impl(self, config_name: Optional[str], overrides: List[str],
                                 run_mode: RunMode, from_shell: bool = True,
                                 validate_sweep_overrides: bool = True) -> DictConfig:
        parsed = OverridesParser.create().parse_overrides(overrides=list(overrides))
        if any(o.key_or_group.startswith("hydra.searchpath") for o in parsed):
            return super()._load_configuration_impl(config_name, overrides, run_mode,
                                                    from_shell, validate_sweep_overrides)
        is_value = [self._is_value(o) for o in parsed]
        values = [o for o, v in zip(parsed, is_value) if v]
        rest = [o.input_line for o, v in zip(parsed, is_value) if not v]
        key = (config_name, tuple(rest), run_mode, validate_sweep_overrides, _job_name())
        memo = self._memo
        base = memo.get(key)
        if base is None:
            base = _Frozen(super()._load_configuration_impl(config_name, rest, run_mode,
                                                            from_shell, validate_sweep_overrides))
            memo[key] = base
            while len(memo) > MEMO_SIZE:
                memo.popitem(last=False)
        else:
            memo.move_to_end(key)
        cfg = base.copy()
        ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
        app = [o for o in parsed if not o.is_hydra_override()]
        with open_dict(cfg.hydra):
            cfg.hydra.overrides.hydra = [o.input_line for o in parsed if o.is_hydra_override()]
            cfg.hydra.overrides.task = [o.input_line for o in app]
            od = cfg.hydra.job.config.override_dirname
            cfg.hydra.job.override_dirname = get_overrides_dirname(
                overrides=app, kv_sep=od.kv_sep, item_sep=od.item_sep,
                exclude_keys=od.exclude_keys)
        return cfg


def _job_name() -> Optional[str]:
    """The name Hydra gives ``hydra.job.name`` where the config sets none (its JobRuntime)."""
    try:
        return str(JobRuntime.instance().get("name"))
    except KeyError:
        return None


def memo_loader(loader):
    """A MemoConfigLoader over ``loader``'s search path (``loader`` itself if it is one, or
    if it is not Hydra's own loader)."""
    if isinstance(loader, MemoConfigLoader) or not isinstance(loader, ConfigLoaderImpl):
        return loader
    return MemoConfigLoader(loader.config_search_path)


def memo_context(context: HydraContext) -> HydraContext:
    """The same Hydra context with a MemoConfigLoader over the same search path."""
    loader = memo_loader(context.config_loader)
    if loader is context.config_loader:
        return context
    return HydraContext(config_loader=loader, callbacks=context.callbacks)


def memoise_compose() -> None:
    """Let ``hydra.compose`` (inside ``initialize_config_dir``) reuse each group choice's
    composition: installs a MemoConfigLoader into the global Hydra instance."""
    from hydra.core.global_hydra import GlobalHydra

    hydra = GlobalHydra.instance().hydra
    if hydra is not None:
        hydra.config_loader = memo_loader(hydra.config_loader)
