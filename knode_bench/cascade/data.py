"""Training data of the cascade from flight logs (paper Sec. IV-A, physical experiments).

The logs come from the configured plant: ``plant=rotorpy`` flies the data spec's circles
with the nominal MPC; ``plant=recorded`` reads the listed parquet logs. Either way the
dataset is built alike: velocity from the positions by central differences (or the
logged velocity, ``velocity: logged``), low-pass filtered with a zero-phase fifth-order
Butterworth filter (scipy.signal.filtfilt) before training, as the paper pre-processes
its Vicon velocities. Rows: traj_id, split, radius, speed, t, x..vz, ax, ay, az.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig
from scipy.signal import butter, filtfilt

from knode_bench.cascade import logs
from knode_bench.physics.layout import TRANSLATIONAL_LAYOUT, Layout

VELOCITY_SOURCES = ("from_positions", "logged")


def lowpass(values: np.ndarray, rate_hz: float, cutoff_hz: float, order: int = 5) -> np.ndarray:
    """Zero-phase Butterworth low-pass of (K, d) samples at rate_hz along axis 0."""
    if not 0 < cutoff_hz < rate_hz / 2:
        raise ValueError(f"data.filter.cutoff_hz must be in (0, {rate_hz / 2:g}) Hz (half the "
                         f"log's sample rate), got {cutoff_hz}")
    b, a = butter(int(order), cutoff_hz, fs=rate_hz)
    return filtfilt(b, a, values, axis=0)


def log_to_samples(log: pd.DataFrame, velocity: str, cutoff_hz: float, order: int,
                   source: str, latency_frames: int = 0,
                   filter_commands: bool = False) -> pd.DataFrame:
    """Translational samples (t, x..vz, ax..az) of one validated log.

    ``latency_frames``: the pose in row k was captured ``latency_frames`` rows before the
    command of row k was sent; the state of row k + latency_frames is paired with the
    command of row k, so each sample holds the state when its command took effect.
    ``filter_commands``: low-pass the commands with the velocity filter too (same bandwidth
    in inputs and labels).
    """
    if latency_frames < 0:
        raise ValueError(f"data.latency_frames must be >= 0, got {latency_frames}")
    if velocity not in VELOCITY_SOURCES:
        raise ValueError(f"data.velocity={velocity!r} is invalid; allowed: "
                         f"{', '.join(VELOCITY_SOURCES)}")
    t = log[logs.TIME].to_numpy(float)
    pos = log[list(logs.POSITION)].to_numpy(float)
    if velocity == "logged":
        missing = [c for c in logs.VELOCITY if c not in log.columns]
        if missing:
            raise logs.FlightLogError(f"{source}: missing column(s) {', '.join(missing)}; "
                                      "data.velocity=logged needs them (or use from_positions)")
        vel = log[list(logs.VELOCITY)].to_numpy(float)
    else:
        vel = np.gradient(pos, t, axis=0)
    rate = 1.0 / float(np.median(np.diff(t)))
    vel = lowpass(vel, rate, cutoff_hz, order)
    n = len(t) - latency_frames
    out = pd.DataFrame({"t": t[:n]})
    lay = TRANSLATIONAL_LAYOUT
    for j, name in enumerate(lay.state):
        col = pos[:, j] if j < 3 else vel[:, j - 3]
        out[name] = col[latency_frames:]
    cmd = log[list(logs.COMMAND)].to_numpy(float)
    if filter_commands:
        cmd = lowpass(cmd, rate, cutoff_hz, order)
    for j, name in enumerate(lay.inputs):
        out[name] = cmd[:n, j]
    return out


def generate(spec: DictConfig) -> tuple[pd.DataFrame, Layout]:
    """The dataset of a cascade data spec: (frame, translational layout)."""
    plant = instantiate(spec.plant, _convert_="all")
    if not hasattr(plant, "logs"):
        raise ValueError(f"plant={plant.name} cannot provide flight logs for the cascade's "
                         "training data; allowed: plant=rotorpy or plant=recorded")
    frames = []
    for split, meta, log in plant.logs(spec):
        df = log_to_samples(log, str(spec.velocity), float(spec.filter.cutoff_hz),
                            int(spec.filter.order), meta["traj_id"], int(spec.latency_frames),
                            bool(spec.filter.commands))
        df.insert(0, "speed", meta["speed"])
        df.insert(0, "radius", meta["radius"])
        df.insert(0, "split", split)
        df.insert(0, "traj_id", meta["traj_id"])
        frames.append(df)
    splits = {s for f in frames for s in f.split.unique()}
    if not {"train", "val"} <= splits:
        raise ValueError(f"the data for {plant.name} has splits {sorted(splits)}; need both "
                         "train and val flights")
    return pd.concat(frames, ignore_index=True), TRANSLATIONAL_LAYOUT
