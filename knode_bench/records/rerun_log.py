"""Offline rerun (.rrd) recording of a flight: 3-D paths, inputs and errors over time."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np


def save_flight_recording(path: Path, run_id: str, t: np.ndarray, pos: np.ndarray,
                          pos_ref: np.ndarray, t_ctrl: np.ndarray, u: np.ndarray,
                          solve_ms: np.ndarray,
                          input_names: Sequence[str] = ("thrust_N", "mx_Nm", "my_Nm", "mz_Nm"),
                          ) -> Path:
    """Write an .rrd with the flown vs reference path and time series; no viewer is spawned.

    Args:
        t, pos, pos_ref: dense samples (M,), (M, 3), (M, 3); s and m.
        t_ctrl, u, solve_ms: per control step (K,), (K, nu), (K,); s, input units, ms.
        input_names: one entity name (with its unit) per input column.
    """
    import rerun as rr

    rec = rr.RecordingStream(application_id="knode_bench", recording_id=run_id)
    rec.save(str(path))
    rec.log("world/reference", rr.LineStrips3D([pos_ref], colors=[[120, 120, 120]]), static=True)
    rec.log("world/flown", rr.LineStrips3D([pos], colors=[[230, 80, 40]]), static=True)
    err = np.linalg.norm(pos - pos_ref, axis=1)
    stride = max(1, len(t) // 2000)  # ~2000 points of the error series are plenty
    rec.send_columns("errors/position_m", indexes=[rr.TimeColumn("time", duration=t[::stride])],
                     columns=rr.Scalars.columns(scalars=err[::stride]))
    idx = [rr.TimeColumn("time", duration=t_ctrl)]
    for j, name in enumerate(input_names):
        rec.send_columns(f"inputs/{name}", indexes=idx, columns=rr.Scalars.columns(scalars=u[:, j]))
    rec.send_columns("solver/solve_ms", indexes=idx, columns=rr.Scalars.columns(scalars=solve_ms))
    rec.flush()
    return Path(path)
