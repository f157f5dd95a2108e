"""Training data of the cascade from flight logs (paper Sec. IV-A, physical experiments).

The logs come from the configured plant: ``plant=rotorpy_se3`` flies the data spec's circles
with the nominal MPC; ``plant=recorded`` reads the listed parquet logs. Either way the
dataset is built alike: velocity from the positions by central differences (or the
logged velocity, ``velocity: logged``), low-pass filtered with a zero-phase fifth-order
Butterworth filter (scipy.signal.filtfilt) before training, as the paper pre-processes
its Vicon velocities. Rows: traj_id, split, radius, speed, t, x..vz, ax, ay, az.
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig
from scipy.signal import butter, filtfilt

from knode_bench.config.checks import declare, flight_duration, integer, list_of, one_of, positive
from knode_bench.evaluation.cascade import CascadeFlight, fly_cascade
from knode_bench.models.physical import TranslationalModel
from knode_bench.physics.layout import TRANSLATIONAL_LAYOUT, Layout
from knode_bench.plants.base import interface_of
from knode_bench.records import flight_log as logs
from knode_bench.training.data import FLIGHT
from knode_bench.trajectories.base import Reference

log = logging.getLogger(__name__)

VELOCITY_SOURCES = ("from_positions", "logged")
CONDITIONS = ("drawn", "mean")  # a lab's run conditions in the data flights (plants/lab.py)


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


def plant_logs(plant, spec: DictConfig) -> list[tuple[str, dict, pd.DataFrame]]:
    """(split, meta, log) of the data spec's flights: flown with the nominal MPC on a
    set-point plant, or the train/val logs of a flight-log plant."""
    if interface_of(plant) == "logs":
        return list(plant.logs())
    return fly_spec_logs(plant, spec)


@declare(train=list_of(FLIGHT, min_length=1), validation=list_of(FLIGHT, min_length=1),
         duration=flight_duration(),
         velocity=one_of(*VELOCITY_SOURCES), latency_frames=integer(0),
         conditions=one_of(*CONDITIONS),
         **{"filter.order": integer(1), "filter.cutoff_hz": positive("Hz")})
def generate(spec: DictConfig) -> tuple[pd.DataFrame, Layout]:
    """The dataset of a cascade data spec: (frame, translational layout)."""
    plant = instantiate(spec.plant, _convert_="all")
    frames = []
    for split, meta, lg in plant_logs(plant, spec):
        df = log_to_samples(lg, str(spec.velocity), float(spec.filter.cutoff_hz),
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


generate.plant_interfaces = ("setpoint", "logs")  # type: ignore[attr-defined]


def nominal_flight(plant, node, reference: Reference, duration: float,
                   seed: int) -> CascadeFlight:
    """Fly ``reference`` with the nominal MPC; mocap, MPC and vehicle from ``node`` (a data
    spec or a task config), mocap noise (and a lab's run conditions, unless the node's
    ``conditions`` is "mean") from ``seed``."""
    vehicle = instantiate(node.vehicle)
    mocap = instantiate(node.mocap, _convert_="all")
    mpc = instantiate(node.mpc, _convert_="all")(model=TranslationalModel(vehicle), vehicle=vehicle)
    return fly_cascade(plant, mocap, mpc, reference, duration, np.random.default_rng(seed),
                       mean_conditions=str(node.get("conditions", "drawn")) == "mean")


def fly_spec_logs(plant, spec) -> list[tuple[str, dict, pd.DataFrame]]:
    """Fly every circle of a data spec with the nominal MPC; (split, meta, log) per flight.

    The noise of flight k is drawn from seed spec.seed + k (train flights first).
    """
    out, k = [], 0
    for split, flights in (("train", spec.train), ("val", spec.validation)):
        for i, f in enumerate(flights):
            reference = instantiate(spec.traj, radius=f.radius, speed=f.speed,
                                    phase=f.get("phase", spec.traj.phase), _convert_="all")
            duration = float(f.get("duration") or spec.duration)
            log.info(f"flying {split} circle r={f.radius} m v={f.speed} m/s on {plant.name} "
                     f"for {duration} s (nominal MPC, noise seed {int(spec.seed) + k})")
            flight = nominal_flight(plant, spec, reference, duration, int(spec.seed) + k)
            if flight.diverged:
                raise RuntimeError(f"data flight {split}{i} (r={f.radius} m) diverged on "
                                   f"{plant.name}; check plant/mpc settings")
            meta = {"traj_id": f"{split}{i}_circle_r{f.radius:g}_v{f.speed:g}",
                    "radius": float(f.radius), "speed": float(f.speed)}
            out.append((split, meta, flight.log))
            k += 1
    return out


def fly_test_log(plant, cfg) -> tuple[str, dict, pd.DataFrame]:
    """Fly the task's reference (cfg.traj, cfg.duration) with the nominal MPC; noise seed cfg.seed."""
    reference = instantiate(cfg.traj, _convert_="all")
    flight = nominal_flight(plant, cfg, reference, float(cfg.duration), int(cfg.seed))
    meta = {"traj_id": f"test_{reference.name}_r{cfg.radius:g}_v{cfg.speed:g}",
            "radius": float(cfg.radius), "speed": float(cfg.speed)}
    return "test", meta, flight.log


def test_logs(plant, cfg) -> list[tuple[str, dict, pd.DataFrame]]:
    """The flights a cascade open-loop task predicts: the test logs of a flight-log plant,
    or the task's reference flown with the nominal MPC on a set-point plant."""
    if interface_of(plant) == "logs":
        return list(plant.test_logs())
    return [fly_test_log(plant, cfg)]
