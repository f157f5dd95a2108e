"""Import task: a source's recorded flights into the cache as flight logs v2.

Writes into the run directory only aggregates: flights.parquet (per flight: rows, crop,
imu_lag found and used, its correlation peak, spikes, missing samples, repeated rows per
group of signals) and cross_check.parquet (our rotor speeds against the authors' processed
files, where the source has them). The logs themselves go to the cache.
"""

from __future__ import annotations

import logging

import pandas as pd
from omegaconf import DictConfig

from knode_bench.experiments.common import build, output_dir
from knode_bench.records.provenance import write_provenance
from knode_bench.records.tables import write_parquet

log = logging.getLogger(__name__)


def run_import(cfg: DictConfig) -> dict:
    """Import cfg.source's flights; returns the summary tables."""
    out = output_dir(cfg)
    source = build(cfg, "source")
    table, cross = source.run()
    write_parquet(table, out / "flights.parquet")
    cross = pd.DataFrame(cross)
    if len(cross):
        write_parquet(cross, out / "cross_check.parquet")
    write_provenance(out, cfg, {"flights": int(len(table))})
    weak = table.loc[table.imu_lag_weak, "flight"].tolist()
    log.info(f"[import {source.name}] {len(table)} flights, {int(table.rows.sum())} airborne "
             f"rows; imu_lag {int(table.imu_lag.min())}..{int(table.imu_lag.max())} samples"
             f" ({len(weak)} weak, given the others' median: {', '.join(weak) or 'none'}); "
             f"whole-row repeats {table.repeats_row_pct.min():.1f}-"
             f"{table.repeats_row_pct.max():.1f} % per flight")
    for row in cross.itertuples():
        log.info(f"[cross-check {row.file}] rotor speeds within {100 * row.median_rel_diff:.2f} %"
                 f" (median) of the authors' at shift {row.best_shift:+d}; our imu_lag "
                 f"{row.imu_lag:+d}")
    return {"out_dir": out, "flights": table, "cross_check": cross}
