"""Learned models from config: a given model file, the cached build, or a fresh build.

``model.checkpoint=PATH`` loads that file. Otherwise the model is identified by the hash of
its resolved training setup (architecture, optimiser, seed, data spec: flights, plant,
vehicle, data-collection MPC) and looked up in ``$KNODE_BENCH_CACHE/models``; a model that
is not there yet is built (its dataset first, if needed), with a message saying so.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Callable, Optional

from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from knode_bench.experiments.common import Progress
from knode_bench.models.io import load_model, read_meta, save_model
from knode_bench.models.physical import NominalModel
from knode_bench.models.residual import ResidualModel
from knode_bench.records.cache import cache_root, spec_hash
from knode_bench.training.data import cached_content_hash, load_or_generate
from knode_bench.training.gp import fit_gp
from knode_bench.training.knode import train_knode

log = logging.getLogger(__name__)
MODEL_VERSION = "1"


def _setup(cfg: DictConfig) -> dict:
    """The training setup: the resolved model config without checkpoint and Hydra keys."""
    node = OmegaConf.to_container(cfg, resolve=True)
    return {k: v for k, v in node.items() if k != "checkpoint" and not k.startswith("_")
            and not (k == "base" and v is None)}  # no base = the 12-D nominal (old hashes)


def model_key(kind: str, cfg: DictConfig) -> str:
    return spec_hash(_setup(cfg), salt=f"{kind}-v{MODEL_VERSION}")


def cached_model_path(kind: str, cfg: DictConfig) -> Path:
    """Where the cache keeps the model of this training setup (stem of the .npz/.json)."""
    return cache_root() / "models" / f"{cfg.name}_{model_key(kind, cfg)}"


def base_model(cfg: DictConfig):
    """The physics part of a hybrid model: cfg.base (by _target_), or the 12-D nominal model."""
    vehicle = instantiate(cfg.vehicle)
    return instantiate(cfg.base, vehicle=vehicle) if cfg.get("base") else NominalModel(vehicle)


def _load_or_build(kind: str, cfg: DictConfig, build: Callable[[], tuple[ResidualModel, dict]],
                   force: bool) -> ResidualModel:
    vehicle = instantiate(cfg.vehicle)
    base = base_model(cfg)
    if cfg.get("checkpoint"):  # load_model names the file and the problem if it is bad
        return load_model(Path(cfg.checkpoint), vehicle, expect_kind=kind, base=base)
    key = model_key(kind, cfg)
    path = cached_model_path(kind, cfg)
    if path.with_suffix(".json").exists() and not force:
        built_on = read_meta(path).get("dataset_hash")
        current = cached_content_hash(cfg.data)
        if current is None or built_on == current:
            return load_model(path, vehicle, expect_kind=kind, base=base)
        log.info(f"model {cfg.name} ({key}) was trained on dataset content {built_on}, but the "
                 f"cached dataset is now {current}: rebuilding it")
    log.info(f"model {cfg.name} ({key}) is not built yet for this training setup: "
             f"{'re' if force else ''}building it -> {path}.npz")
    model, extra = build()
    save_model(model, path, {"config_hash": key, **extra,
                             "setup": _setup(cfg)})
    return load_model(path, vehicle, expect_kind=kind, base=base)


def knode_model(name: str, vehicle: DictConfig, checkpoint, seed: int, data_fraction: float,
                architecture: DictConfig, training: DictConfig, data: DictConfig,
                base: Optional[DictConfig] = None, force: bool = False,
                progress: bool = True) -> ResidualModel:
    node = {"name": name, "vehicle": vehicle, "checkpoint": checkpoint, "seed": seed,
            "data_fraction": data_fraction, "architecture": architecture, "training": training,
            "data": data}
    if base is not None:
        node["base"] = base
    cfg = OmegaConf.create(node)

    def build():
        dataset = load_or_generate(cfg.data)
        arch = cfg.architecture
        res = train_knode(dataset, instantiate(cfg.vehicle), list(arch.inputs),
                          list(arch.outputs), list(arch.hidden), arch.activation,
                          instantiate(cfg.training), int(seed), name,
                          Progress(f"train {name}", progress), float(data_fraction),
                          base_model(cfg))
        log.info(f"trained {name} in {res.seconds:.1f} s, best validation loss {res.best_val:.4e}")
        return res.model, {"dataset_hash": dataset.content_hash, "train_seconds": res.seconds,
                           "best_val_loss": res.best_val, "seed": int(seed),
                           "history": res.history}

    return _load_or_build("KNODEModel", cfg, build, force)


def gp_model(name: str, vehicle: DictConfig, checkpoint, seed: int, inputs, outputs,
             n_points: int, restarts: int, data: DictConfig, ard: bool = False,
             base: Optional[DictConfig] = None, force: bool = False,
             progress: bool = True) -> ResidualModel:
    node = {"name": name, "vehicle": vehicle, "checkpoint": checkpoint, "seed": seed,
            "inputs": inputs, "outputs": outputs, "n_points": n_points, "restarts": restarts,
            "data": data, "ard": bool(ard)}
    if base is not None:
        node["base"] = base
    cfg = OmegaConf.create(node)

    def build():
        dataset = load_or_generate(cfg.data)
        hold = int(round(cfg.data.mpc.dt / dataset.sample_dt))
        model, seconds, _ = fit_gp(dataset, instantiate(cfg.vehicle), list(inputs), list(outputs),
                                   int(n_points), int(restarts), int(seed), hold, name,
                                   ard=bool(ard), base=base_model(cfg))
        log.info(f"fitted {name} on {n_points} points in {seconds:.1f} s")
        return model, {"dataset_hash": dataset.content_hash, "train_seconds": seconds,
                       "seed": int(seed)}

    return _load_or_build("GPModel", cfg, build, force)
