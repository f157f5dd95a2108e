"""Data-generation task: fly the training/validation circles and store them as parquet."""

from __future__ import annotations

import logging

from omegaconf import DictConfig

from knode_bench.experiments.common import output_dir
from knode_bench.records.provenance import write_provenance
from knode_bench.training.data import load_or_generate, save_dataset

log = logging.getLogger(__name__)


def run_generate_data(cfg: DictConfig) -> dict:
    """Write data.parquet + data.json (content hash) into the run directory; cache it too."""
    out = output_dir(cfg)
    ds = load_or_generate(cfg.data)
    save_dataset(ds.frame, cfg.data, out, ds.layout)
    write_provenance(out, cfg, {"dataset_hash": ds.content_hash, "spec_hash": ds.spec_hash})
    counts = ds.frame.groupby("traj_id").size()
    for tid, n in counts.items():
        log.info(f"  {tid}: {n} samples")
    log.info(f"dataset {ds.spec_hash} (content {ds.content_hash}): {len(ds.frame)} samples "
             f"in {len(counts)} flights -> {out}")
    return {"out_dir": out, "dataset": ds}
