"""Parquet tables written atomically (temp file + rename): a killed run leaves no torn file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Mapping

import pandas as pd

METRIC_COLUMNS = ("run_id", "task", "model", "traj", "radius", "speed", "plant", "seed",
                  "metric", "value")


def write_parquet(df: pd.DataFrame, path: Path) -> Path:
    """Write df to path atomically; returns path.

    No dictionary encoding: pyarrow's dictionary encoder is most of the time of writing a
    job's steps table (1000 rows x 40 float columns, values that do not repeat), and snappy
    still compresses the repeated strings of the long-form tables."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        df.to_parquet(tmp, index=False, use_dictionary=False)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def metrics_frame(ids: Mapping[str, object], metrics: Mapping[str, float]) -> pd.DataFrame:
    """Long-form metrics table: one row per metric, identity columns repeated."""
    missing = [c for c in METRIC_COLUMNS[:-2] if c not in ids]
    if missing:
        raise ValueError(f"metrics rows need identity columns {missing}")
    rows = [{**{c: ids[c] for c in METRIC_COLUMNS[:-2]}, "metric": k, "value": float(v)}
            for k, v in metrics.items()]
    return pd.DataFrame(rows, columns=list(METRIC_COLUMNS))
