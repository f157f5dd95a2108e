"""Training task: (re)build a learned model from its config; write it and its record."""

from __future__ import annotations

import json
import logging
import shutil

import pandas as pd
from omegaconf import DictConfig

from knode_bench.experiments.common import build, output_dir
from knode_bench.models.io import read_meta
from knode_bench.records.provenance import write_provenance
from knode_bench.records.tables import metrics_frame, write_parquet
from knode_bench.training.build import cached_model_path
from knode_bench.experiments.envelope import training_histograms
from knode_bench.training.coverage import coverage_metrics
from knode_bench.training.data import load_or_generate

log = logging.getLogger(__name__)


def _coverage(cfg: DictConfig, dataset_hash: str) -> tuple[dict, pd.DataFrame | None]:
    """What the model's training flights cover (training.coverage), from the cached dataset
    it was trained on: the metrics and the histograms (None without data)."""
    data = cfg.model.get("data")
    if data is None:
        return {}, None
    dataset = load_or_generate(data)
    if dataset.content_hash != dataset_hash:
        raise RuntimeError(f"model {cfg.model.name} was trained on dataset {dataset_hash}, "
                           f"but its data spec gives {dataset.content_hash}")
    return coverage_metrics(dataset), training_histograms(dataset)


def run_train(cfg: DictConfig) -> dict:
    """Train cfg.model afresh (also refreshing the cache) and copy the model file here."""
    out = output_dir(cfg)
    model = build(cfg, "model", force=True, progress=bool(cfg.progress))
    kind = type(model).__name__
    stem = cached_model_path(kind, cfg.model)
    out.mkdir(parents=True, exist_ok=True)
    for suffix in (".npz", ".json"):
        shutil.copyfile(stem.with_suffix(suffix), out / f"model{suffix}")
    meta = read_meta(out / "model")
    ids = {"run_id": f"train-{meta['config_hash']}", "task": "train", "model": model.name,
           "traj": "circle", "radius": float("nan"), "speed": float("nan"),
           "plant": str(cfg.plant.name), "seed": int(cfg.seed)}
    covered, histograms = _coverage(cfg, meta["dataset_hash"])
    metrics = {"train_seconds": meta["train_seconds"], **model.describe(), **covered}
    if histograms is not None:
        histograms.insert(0, "model", model.name)
        histograms.insert(1, "seed", int(cfg.seed))
        write_parquet(histograms, out / "coverage.parquet")
    if "best_val_loss" in meta:
        metrics["best_val_loss"] = meta["best_val_loss"]
        hist = pd.DataFrame(meta["history"], columns=["epoch", "train_loss", "val_loss"])
        hist.insert(0, "seed", int(cfg.seed))
        write_parquet(hist, out / "history.parquet")
    write_parquet(metrics_frame(ids, metrics), out / "metrics.parquet")
    write_provenance(out, cfg, {"model_hash": meta["config_hash"],
                                "dataset_hash": meta["dataset_hash"]})
    log.info(f"{model.name}: {json.dumps(metrics)} -> {out / 'model.npz'}")
    return {"out_dir": out, "model": model, "metrics": metrics}
