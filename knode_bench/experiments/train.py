"""Training task: (re)build a learned model from its config; write it and its record."""

from __future__ import annotations

import inspect
import json
import logging
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd
from hydra.utils import get_object
from omegaconf import DictConfig, OmegaConf

from knode_bench.config.resolved import resolved_node
from knode_bench.experiments.common import build_node, output_dir
from knode_bench.models.io import read_meta
from knode_bench.physics.layout import T_VEL, TRANSLATIONAL_LAYOUT
from knode_bench.records.provenance import write_provenance
from knode_bench.records.tables import metrics_frame, write_parquet
from knode_bench.training.build import cached_model_path
from knode_bench.experiments.envelope import training_histograms
from knode_bench.training.coverage import coverage_metrics
from knode_bench.training.data import load_or_generate

log = logging.getLogger(__name__)


GAIN_STEP = 0.1  # m/s^2, central-difference step of the command in command_gain
GAIN_SAMPLES = 2000  # training samples (evenly spaced) the command gain is taken over


def command_gain(model, x: np.ndarray, u: np.ndarray) -> dict[str, float]:
    """How strongly a translational model believes the acceleration command acts: per axis,
    the median over samples of d(vdot_i)/d(a_i) (1: the double integrator; a residual that
    reads the command changes it). x (K, 6) m, m/s; u (K, 3) m/s^2."""
    out = {}
    for i, axis in enumerate("xyz"):
        step = np.zeros(3)
        step[i] = GAIN_STEP
        hi = model.xdot(x, u + step)[:, T_VEL][:, i]
        lo = model.xdot(x, u - step)[:, T_VEL][:, i]
        out[f"command_gain_{axis}"] = float(np.median((hi - lo) / (2 * GAIN_STEP)))
    return out


def _coverage(cfg: DictConfig, dataset_hash: str, model) -> tuple[dict, pd.DataFrame | None]:
    """What the model's training flights cover (training.coverage), from the cached dataset
    it was trained on: the metrics (with a translational model's command gain on them) and
    the histograms (None without data)."""
    data = cfg.model.get("data")
    if data is None:
        return {}, None
    dataset = load_or_generate(data)
    if dataset.content_hash != dataset_hash:
        raise RuntimeError(f"model {cfg.model.name} was trained on dataset {dataset_hash}, "
                           f"but its data spec gives {dataset.content_hash}")
    metrics = coverage_metrics(dataset)
    if dataset.layout == TRANSLATIONAL_LAYOUT:
        train = dataset.frame[dataset.frame.split == "train"]
        rows = np.unique(np.linspace(0, len(train) - 1, GAIN_SAMPLES).astype(int))
        sample = train.iloc[rows]
        metrics.update(command_gain(model, sample[list(dataset.layout.state)].to_numpy(),
                                    sample[list(dataset.layout.inputs)].to_numpy()))
    return metrics, training_histograms(dataset)


@dataclass(frozen=True)
class _Trained:
    """One seed's model as the train task records it."""

    model: object
    meta: dict  # the model file's JSON
    metrics: dict
    rows: pd.DataFrame  # metrics.parquet rows
    coverage: Optional[pd.DataFrame]  # coverage.parquet rows (None without data)
    history: Optional[pd.DataFrame]  # history.parquet rows (None for a GP)


def _train_one(cfg: DictConfig, out: Path, seed: int, force: bool,
               together: Optional[list[int]], stem_name: str) -> _Trained:
    """Build the model of one seed (``force``: afresh; else an ensemble sibling's fresh
    cache entry) with ``together`` (a KNODE's other seeds, trained with it), and copy its
    files into ``out`` as ``stem_name``.npz/.json."""
    node = dict(resolved_node(cfg, "model"))
    node["seed"] = int(seed)
    kwargs = {} if together is None else {"together": together}
    model = build_node(node, force=force, progress=bool(cfg.progress), **kwargs)
    stem = cached_model_path(type(model).__name__, OmegaConf.create(node))
    for suffix in (".npz", ".json"):
        shutil.copyfile(stem.with_suffix(suffix), out / f"{stem_name}{suffix}")
    meta = read_meta(out / stem_name)
    ids = {"run_id": f"train-{meta['config_hash']}", "task": "train", "model": model.name,
           "traj": "circle", "radius": float("nan"), "speed": float("nan"),
           "plant": str(cfg.plant.name), "seed": int(seed)}
    covered, histograms = _coverage(cfg, meta["dataset_hash"], model)
    metrics = {"train_seconds": meta["train_seconds"], **model.describe(), **covered}
    if histograms is not None:
        histograms.insert(0, "model", model.name)
        histograms.insert(1, "seed", int(seed))
    hist = None
    if "best_val_loss" in meta:
        metrics["best_val_loss"] = meta["best_val_loss"]
        hist = pd.DataFrame(meta["history"], columns=["epoch", "train_loss", "val_loss"])
        hist.insert(0, "seed", int(seed))
    log.info(f"{model.name} seed {seed}: {json.dumps(metrics)} -> {out / stem_name}.npz")
    return _Trained(model, meta, metrics, metrics_frame(ids, metrics), histograms, hist)


def run_train(cfg: DictConfig) -> dict:
    """Train cfg.model afresh (also refreshing the cache) and copy the model file here.

    ``seeds=[...]``: train those seeds of the model in one job; a KNODE's seeds train
    together as one vectorised ensemble (each equals its lone training; files
    ``model_seed<s>.npz``), a GP's one after another."""
    out = output_dir(cfg)
    out.mkdir(parents=True, exist_ok=True)
    seeds = [int(s) for s in cfg.seeds] if cfg.get("seeds") else [int(cfg.seed)]
    ensemble = len(seeds) > 1 and "together" in inspect.signature(
        get_object(cfg.model._target_)).parameters
    done = []
    for i, seed in enumerate(seeds):
        # an ensemble's first seed trains every seed afresh; the others read their entries
        first = i == 0 or not ensemble
        done.append(_train_one(cfg, out, seed, force=first,
                               together=seeds[1:] if ensemble and first else None,
                               stem_name="model" if len(seeds) == 1 else f"model_seed{seed}"))
    write_parquet(pd.concat([d.rows for d in done], ignore_index=True), out / "metrics.parquet")
    for name, parts in (("coverage.parquet", [d.coverage for d in done]),
                        ("history.parquet", [d.history for d in done])):
        parts = [p for p in parts if p is not None]
        if parts:
            write_parquet(pd.concat(parts, ignore_index=True), out / name)
    meta = done[0].meta
    write_provenance(out, cfg, {"model_hash": meta["config_hash"],
                                "dataset_hash": meta["dataset_hash"],
                                **({"seeds": seeds,
                                    "model_hashes": [d.meta["config_hash"] for d in done]}
                                   if len(seeds) > 1 else {})})
    return {"out_dir": out, "model": done[0].model, "metrics": done[0].metrics,
            "models": [d.model for d in done]}
