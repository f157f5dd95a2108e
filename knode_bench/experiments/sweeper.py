"""A Hydra sweeper that leaves out, before launch, the jobs whose results already exist.

``SkippingSweeper`` (the studies select it: ``override /hydra/sweeper: skipping``, i.e.
conf/hydra/sweeper/skipping.yaml, whose target is named in the hydra_plugins namespace, where
Hydra loads sweepers from) is Hydra's basic sweeper with three changes. Before a batch is
launched, every job whose directory holds an ``ok`` marker (``job.json``) with the same
*source key* is dropped; and the batch is not composed once more in the launching process
(Hydra's ``validate_batch_is_legal``: ~0.1 s a job, minutes for a grid), since the
preflight has composed and checked jobs covering every value of the grid and each job
checks itself. The source key is cheap to compute without composing the job: the job's
overrides, the task's config name and the content hash of everything the job's config is
composed from (:func:`config_sources_hash`: the parsed YAML files of ``conf/`` and of
``hydra.searchpath``, comments aside, and the structured schemas in Hydra's ConfigStore,
which the package's Python code declares, with their value types). So an edit to a comment,
a docstring or a function body leaves the key as it was, and a no-op re-run after it stays a
no-op. When the key matches, the job's resolved config, and so its config hash, is the one
the marker was written for; when anything differs the job is launched and ``run_job`` makes
the authoritative check on the full config hash (and skips it if that still matches). Jobs left
out keep their markers, so the sweep summary lists them as reused.

Third, jobs named in ``seed_free`` run for the sweep's first seed only
(:func:`knode_bench.config.sweep.drop_seed_repeats`; the pipeline's pending count and
sweep.json use the same expansion).

Fourth, the jobs are launched with the first job of each group that shares trained models
first (:func:`knode_bench.config.sweep.leaders_first`, groups by ``cell_keys``), so that
the workers train distinct models side by side instead of waiting on each other's lock.

Only sweeps whose job directories are named by their overrides (``subdir:
${hydra.job.override_dirname}``, as every study's) can be filtered: with the job number in
the name, dropping a job would rename the others, so such sweeps run as with the basic sweeper.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, ListConfig, OmegaConf
import yaml

from knode_bench.config import CONF_DIR
from knode_bench.config.hydra_private import BasicSweeper, get_overrides_dirname
from knode_bench.config.loader import memo_context
from knode_bench.config.resolvers import dirname
from knode_bench.config.sweep import drop_seed_repeats, leaders_first
from knode_bench.records.cache import spec_hash
from knode_bench.records.markers import read_marker

log = logging.getLogger("knode_bench.sweep")
PACKAGE_DIR = Path(__file__).resolve().parents[1]


def _files(root: Path, patterns: Iterable[str]) -> list[Path]:
    return sorted(p for pattern in patterns for p in root.rglob(pattern)
                  if "__pycache__" not in p.parts)


def _config_roots(searchpath: Sequence[str]) -> list[Path]:
    """conf/ and the searchpath's file:// directories (where a job's YAML files come from)."""
    return [CONF_DIR] + [Path(p.removeprefix("file://")) for p in searchpath
                         if p.startswith("file://")]


@functools.lru_cache(maxsize=16)
def source_hash(searchpath: tuple[str, ...] = ()) -> str:
    """sha256 (16 hex) of conf/ and the searchpath's YAMLs and the package's sources, byte
    for byte: the code version of a cached artefact that code computes (recorded flights)."""
    digest = hashlib.sha256()
    roots = [(root, ("*.yaml",)) for root in _config_roots(searchpath)]
    for root, patterns in [*roots, (PACKAGE_DIR, ("*.py",))]:
        for path in _files(root, patterns):
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def _yaml_content(path: Path) -> str:
    """A YAML file's meaning for Hydra: its data (comments dropped) and its ``# @package``
    header, which Hydra reads from a comment."""
    text = path.read_text()
    header = [line.strip() for line in text.splitlines() if line.startswith("# @package")]
    data = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    return json.dumps({"header": header, "data": data}, sort_keys=True, default=repr)


def _node_types(node: Any) -> Any:
    """The value types of a structured config node (its dataclass and each field's node
    kind: an int default read as a float is another config)."""
    if isinstance(node, DictConfig):
        kind = OmegaConf.get_type(node)
        return [getattr(kind, "__qualname__", repr(kind)),
                {str(k): _node_types(node._get_node(k)) for k in node.keys()}]
    if isinstance(node, ListConfig):
        return [_node_types(node._get_node(i)) for i in range(len(node))]
    return type(node).__name__


def _store_entries(tree: dict, prefix: str = "") -> Iterable[tuple[str, Any]]:
    for name in sorted(tree):
        item = tree[name]
        if isinstance(item, dict):
            yield from _store_entries(item, f"{prefix}{name}/")
        else:
            yield f"{prefix}{name}", item


@functools.lru_cache(maxsize=16)
def config_sources_hash(searchpath: tuple[str, ...] = ()) -> str:
    """sha256 (16 hex) of what a job's config is composed from: the data of conf/ and the
    searchpath's YAML files, the package's schemas in Hydra's ConfigStore (values and
    types; registered from its dataclasses and signatures; Hydra's own entries only shape
    the hydra node) and the Hydra and OmegaConf versions. Comments, docstrings and function
    bodies are not in it. The same in every process: the pipeline's check before launch,
    the sweeper's, and the job that writes its marker."""
    import hydra
    import omegaconf
    from hydra.core.config_store import ConfigStore

    from knode_bench.config.schema import register_configs

    register_configs()
    digest = hashlib.sha256(f"hydra {hydra.__version__} omegaconf {omegaconf.__version__}".encode())
    for root in _config_roots(searchpath):
        for path in _files(root, ("*.yaml",)):
            digest.update(str(path.relative_to(root)).encode() + b"\0"
                          + _yaml_content(path).encode() + b"\0")
    for name, entry in _store_entries(ConfigStore.instance().repo):
        if getattr(entry, "provider", None) is not None:
            continue  # Hydra's and its plugins' own configs: the hydra node, in no config hash
        node = getattr(entry, "node", entry)
        described = (OmegaConf.to_yaml(node), _node_types(node), getattr(entry, "package", None))
        digest.update(name.encode() + b"\0" + json.dumps(described, default=repr).encode())
    return digest.hexdigest()[:16]


def source_key(config_name: str, overrides: Sequence[str], searchpath: Sequence[str] = ()) -> str:
    """The job's source key (see the module docstring)."""
    return spec_hash({"config": config_name, "overrides": sorted(overrides),
                      "sources": config_sources_hash(tuple(searchpath))})


def job_dirname(overrides: Sequence[str], exclude_keys: Sequence[str], item_sep: str = ",",
                kv_sep: str = "=") -> str:
    """A job's directory name: ``hydra.job.override_dirname`` of these overrides, as Hydra
    computes it, through the studies' ``dirname`` resolver (config.resolvers)."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    return dirname(get_overrides_dirname(parsed, list(exclude_keys), item_sep, kv_sep))


def is_done(job_dir: Path, key: str) -> bool:
    marker = read_marker(job_dir)
    return bool(marker) and marker.get("status") == "ok" and marker.get("source_key") == key


def pending(jobs: Sequence[Sequence[str]], sweep_dir: Path, config_name: str,
            exclude_keys: Sequence[str], searchpath: Sequence[str] = ()) -> list[list[str]]:
    """The jobs (override lists) that have no ok result for their source key."""
    return [list(job) for job in jobs
            if not is_done(sweep_dir / job_dirname(job, exclude_keys),
                           source_key(config_name, job, searchpath))]


class SkippingSweeper(BasicSweeper):
    """BasicSweeper that drops done jobs before validating and launching a batch, and hands
    its launcher a Hydra context whose loader composes each group choice once per worker
    (:mod:`knode_bench.config.loader`; the same configs, a fraction of the time).

    ``seed_free`` (``hydra.sweeper.seed_free`` in a study's YAML): jobs whose results do
    not depend on the seed run for the sweep's first seed only
    (:func:`knode_bench.config.sweep.drop_seed_repeats`).
    ``cell_keys``: the overrides that only choose where a job evaluates (jobs differing
    only in them share their trained models); the launch order is
    :func:`~knode_bench.config.sweep.leaders_first`'s.
    """

    def __init__(self, max_batch_size: Optional[int] = None,
                 params: Optional[Dict[str, str]] = None,
                 seed_free: Sequence[str] = (),
                 cell_keys: Sequence[str] = ("traj", "radius", "speed", "scenario",
                                             "event")) -> None:
        # Hydra's BasicSweeper.__init__ names its class through its module's globals
        # (super(BasicSweeper, self)). A plugin scan later in this process re-executes that
        # module (Hydra's Singleton.set_state does one whenever a launcher runs a job in the
        # launching process: joblib with one worker), and the name then points to a new
        # class that is not this one's base. So its fields are set here (hydra-core 1.3).
        Sweeper.__init__(self)
        self.overrides: Optional[Sequence[Sequence[Sequence[str]]]] = None
        self.batch_index = 0
        self.max_batch_size = max_batch_size
        self.params = dict(params or {})
        self.hydra_context: Optional[HydraContext] = None
        self.config: Optional[DictConfig] = None
        self.launcher = None
        self.seed_free = [str(s) for s in (seed_free or ())]
        self.cell_keys = [str(k) for k in (cell_keys or ())]

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction,
              config: DictConfig) -> None:
        super().setup(hydra_context=memo_context(hydra_context), task_function=task_function,
                      config=config)

    def _filterable(self) -> bool:
        subdir = OmegaConf.to_container(self.config.hydra.sweep, resolve=False).get("subdir", "")
        return "override_dirname" in str(subdir) and "job.num" not in str(subdir)

    def sweep(self, arguments: List[str]) -> Any:
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        overrides = parser.parse_overrides(self._parse_config() + list(arguments))
        batches = self.split_arguments(overrides, self.max_batch_size)
        if self.seed_free:
            kept = drop_seed_repeats([job for b in batches for job in b], self.seed_free)
            size = self.max_batch_size or max(1, len(kept))
            batches = [kept[i:i + size] for i in range(0, len(kept), size)]
        sweep_dir = Path(self.config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        OmegaConf.save(self.config, sweep_dir / "multirun.yaml")
        total = sum(len(b) for b in batches)
        if self._filterable():
            od = self.config.hydra.job.config.override_dirname
            name = str(self.config.hydra.job.config_name)
            search = [str(s) for s in self.config.hydra.searchpath]
            batches = [pending(b, sweep_dir, name, list(od.exclude_keys), search)
                       for b in batches]
        batches = [leaders_first(b, self.cell_keys) for b in batches]
        todo = sum(len(b) for b in batches)
        if todo < total:
            log.info(f"{total - todo} of {total} jobs already done for the same sources: "
                     f"left out before launch ({todo} to run)")
        returns, index = [], 0
        for batch in (b for b in batches if b):
            # no validate_batch_is_legal: see the module docstring
            results = self.launcher.launch(batch, initial_job_idx=index)
            for r in results:
                _ = r.return_value  # raises if a job failed outside run_job's protocol
            index += len(batch)
            returns.append(results)
        return returns
