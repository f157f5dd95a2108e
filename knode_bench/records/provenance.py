"""Provenance of a run: resolved config, its content hash, git commit, seed, versions."""

from __future__ import annotations

import functools
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf
from omegaconf._utils import OmegaConfDumper

from knode_bench.config.resolved import resolved
from knode_bench.records.cache import spec_hash


# Keys that change no result: where a run is written, how it reports progress and which
# trainings it groups (train_together: each member equals its lone training). The
# content hash, and so the run id and the sweep's skip decision, ignore them, so the same
# job has the same id wherever its study directory is and on whichever launcher it ran.
VOLATILE_KEYS = ("progress", "output_dir", "study_root", "train_together")


def config_hash(cfg: DictConfig) -> str:
    """sha256 (first 16 hex digits) of the resolved config as sorted JSON, without the
    VOLATILE_KEYS and presentation metadata (records.cache.METADATA_KEYS)."""
    node = resolved(cfg)
    return spec_hash({k: v for k, v in node.items() if k not in VOLATILE_KEYS})


@functools.lru_cache(maxsize=4)
def git_commit(cwd: Path | None = None) -> str:
    """Current commit (with '-dirty' if the tree has changes), or 'unknown' outside git.

    Looked up once per process (two git calls; a sweep worker writes hundreds of records)."""
    try:
        root = Path(cwd or Path(__file__).resolve().parent)
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                             text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True, timeout=10).stdout
        return sha + ("-dirty" if dirty.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# Packages whose version can change a run's numbers (floating point paths, solvers, defaults).
_NUMERIC_PACKAGES = ("numpy", "scipy", "casadi", "torch", "scikit-learn", "rotorpy")


@functools.cache
def package_versions() -> dict[str, str]:
    """Installed versions of the packages that produce the numbers ("absent" if missing).

    Constant for a process (cached: a sweep worker writes hundreds of records); callers
    must not mutate the returned dict."""
    out = {}
    for name in _NUMERIC_PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


@functools.cache
def machine() -> dict[str, str]:
    """CPU model and widest vector extension: float results (BLAS, torch, libmvec) can differ
    in the last bits between CPUs with different SIMD, so results record where they ran.
    Cached like :func:`package_versions`."""
    model, flags = platform.processor() or platform.machine(), set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                model = value.strip()
            elif key.strip() == "flags":
                flags = set(value.split())
                break
    except OSError:
        pass
    simd = next((f for f in ("avx512f", "avx2", "avx", "sse4_2", "neon", "asimd") if f in flags),
                "unknown")
    return {"arch": platform.machine(), "cpu": model, "simd": simd}


class _ConfigDumper(getattr(yaml, "CDumper", yaml.Dumper)):  # type: ignore[misc]
    """OmegaConf's YAML dumper (strings that read as numbers or booleans quoted) on
    libyaml's emitter where installed: ~10x faster than PyYAML's pure-Python one."""


_ConfigDumper.add_representer(str, OmegaConfDumper.str_representer)


def yaml_text(cfg: Any) -> str:
    """``OmegaConf.to_yaml(cfg)`` (interpolations kept) on libyaml's emitter (tested equal)."""
    return yaml.dump(OmegaConf.to_container(cfg, resolve=False, enum_to_str=True),
                     default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=_ConfigDumper)


def config_yaml(cfg: DictConfig) -> str:
    """``OmegaConf.to_yaml(cfg, resolve=True)``, from the job's resolved copy (tested equal)."""
    return yaml.dump(resolved(cfg), default_flow_style=False, allow_unicode=True,
                     sort_keys=False, Dumper=_ConfigDumper)


def write_provenance(out_dir: Path, cfg: DictConfig, extra: dict[str, Any]) -> dict[str, Any]:
    """Write config.yaml (resolved) and provenance.json into out_dir; returns the record."""
    versions = package_versions()
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "config.yaml").write_text(config_yaml(cfg))
    record = {
        "config_hash": config_hash(cfg),
        "git_commit": git_commit(),
        "seed": int(cfg.seed),
        "python": platform.python_version(),
        "numpy": versions["numpy"],    # top-level keys of earlier records
        "casadi": versions["casadi"],
        "packages": dict(versions),
        "machine": dict(machine()),
        **extra,
    }
    (out_dir / "provenance.json").write_text(json.dumps(record, indent=2, default=str))
    return record
