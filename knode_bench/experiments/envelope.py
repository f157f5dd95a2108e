"""A run's out-of-envelope share: its flight against its learned model's training flights.

``envelope_metrics(cfg, t, vel)`` gives ``out_of_envelope``, the share of the flight's
(velocity, acceleration) samples outside the training data's envelope
(:mod:`knode_bench.evaluation.envelope`), for a model with a data spec whose dataset is in
the cache (it is whenever the model was trained or loaded from the cache); nothing for
the nominal model, or when no such dataset exists (nothing is generated for it).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from knode_bench.evaluation.envelope import (Envelope, fit_envelope, histogram_frame, kinematics,
                                             outside_fraction)
from knode_bench.training.data import Dataset, dataset_meta_path, load_dataset

VELOCITY = ("vx", "vy", "vz")  # the state columns of the velocity, m/s


def training_samples(dataset: Dataset) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(flight index, kinematics' samples (K, 6), their times (K,) s) of every training
    flight of ``dataset`` with samples; [] when its layout has no 3-D velocity."""
    state = list(dataset.layout.state)
    if not set(VELOCITY) <= set(state):
        return []
    cols = [state.index(c) for c in VELOCITY]
    parts = [(k, *kinematics(tr.t, tr.x[:, cols]))
             for k, tr in enumerate(dataset.trajectories("train"))]
    return [p for p in parts if len(p[1])]


def training_histograms(dataset: Dataset) -> Optional[pd.DataFrame]:
    """histogram_frame of the training flights' samples pooled (None without any): what
    the data covers, for the report's comparison with the evaluation flights (#14)."""
    parts = training_samples(dataset)
    return histogram_frame(np.vstack([p[1] for p in parts])) if parts else None


@lru_cache(maxsize=8)  # per process: a sweep worker fits each dataset's envelope once
def _envelope(directory: str, written_ns: int) -> Optional[Envelope]:
    """The envelope of the dataset in ``directory`` (``written_ns``: its data.json's
    modification time, so a regenerated dataset is fitted again)."""
    parts = training_samples(load_dataset(Path(directory)))
    if not parts:
        return None
    return fit_envelope(np.vstack([p[1] for p in parts]),
                        np.concatenate([np.full(len(p[2]), p[0]) for p in parts]),
                        np.concatenate([p[2] for p in parts]))


def envelope_metrics(cfg: DictConfig, t: np.ndarray, vel: np.ndarray) -> dict[str, float]:
    """{'out_of_envelope': share in [0, 1]} of the flight with times t (K,) s and
    velocities vel (K, 3) m/s, against cfg.model's training data; {} without one."""
    # the model's data spec, or that of the offline model an online model starts from
    spec = (OmegaConf.select(cfg, "model.data", default=None)
            or OmegaConf.select(cfg, "model.offline.data", default=None))
    if not isinstance(spec, DictConfig):
        return {}
    meta = dataset_meta_path(spec)
    if not meta.exists():
        return {}
    envelope = _envelope(str(meta.parent), meta.stat().st_mtime_ns)
    if envelope is None:
        return {}
    return {"out_of_envelope": outside_fraction(envelope, kinematics(t, vel)[0])}
