"""Training data: nominal MPC flown on the true plant along circles, sampled every 2 ms.

A dataset is one long-form-per-sample parquet table (one row per plant sample) plus a JSON
sidecar with the spec and a content hash of the numbers:

    columns: traj_id, split ("train" | "val"), radius, speed, t (s), the 12 states, the 4
    inputs (applied from t to t + dt, zero-order hold), dx_<state> (the plant's exact
    derivative: a diagnostic only, never a training label).
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from knode_bench.config.checks import (MAX_FLIGHT_S, Rule, declare, flight_duration, is_number,
                                       list_of, one_of)
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models.physical import NominalModel
from knode_bench.physics.motors import rotor_wrench
from knode_bench.records.flight_log import ROTOR_SPEEDS
from knode_bench.physics.layout import (INPUT_NAMES, QUADROTOR_LAYOUT, STATE_NAMES, Layout,
                                       layout_from_dict)
from knode_bench.records.cache import cache_root, spec_hash
from knode_bench.records.locks import exclusive
from knode_bench.records.markers import write_json_atomic
from knode_bench.records.tables import write_parquet

log = logging.getLogger(__name__)
DATA_VERSION = "1"


def _flight_ok(f) -> bool:
    d = f.get("duration")
    return (is_number(f.get("radius")) and f["radius"] > 0 and is_number(f.get("speed"))
            and f["speed"] > 0 and (d is None or (is_number(d) and 0 < d <= MAX_FLIGHT_S)))


FLIGHT = Rule(_flight_ok, f"{{radius: > 0 m, speed: > 0 m/s, duration: null or in (0, "
                          f"{MAX_FLIGHT_S:g}] s}}")


@dataclass(frozen=True)
class Trajectory:
    """One recorded flight: t (K,), x (K, nx), u (K, nu) with u[i] applied on [t_i, t_i+1)."""

    traj_id: str
    split: str
    radius: float
    speed: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray


@dataclass(frozen=True)
class Dataset:
    """Samples of recorded flights in one table; ``layout`` names its state/input columns."""

    frame: pd.DataFrame
    content_hash: str
    spec_hash: str
    layout: Layout = QUADROTOR_LAYOUT

    def trajectories(self, split: str) -> list[Trajectory]:
        out = []
        for tid, g in self.frame[self.frame.split == split].groupby("traj_id", sort=True):
            out.append(Trajectory(str(tid), split, float(g.radius.iloc[0]), float(g.speed.iloc[0]),
                                  g.t.to_numpy(), g[list(self.layout.state)].to_numpy(),
                                  g[list(self.layout.inputs)].to_numpy()))
        return out

    @property
    def sample_dt(self) -> float:
        t = self.frame.t.to_numpy()
        return float(np.median(np.diff(t[: min(len(t), 100)])))


def content_hash(frame: pd.DataFrame) -> str:
    """sha256 of the column names and the numbers (independent of the parquet writer)."""
    h = hashlib.sha256(",".join(frame.columns).encode())
    for col in frame.columns:
        vals = frame[col].to_numpy()
        if vals.dtype.kind in "OUST":
            h.update("\x1f".join(map(str, vals)).encode())
        else:
            h.update(np.ascontiguousarray(vals, dtype=float).tobytes())
    return h.hexdigest()[:16]


# what a dataset's input columns hold: the MPC's commands (held over each step, as their
# settled wrench) or the wrench of the rotors' actual speeds (a plant with motors reports
# them): what a motor-aware MPC's model is driven by
INPUT_SOURCES = ("commanded", "rotors")


def record_flight(plant, mpc, reference, duration: float, inputs: str = "commanded"):
    """Fly and return dense (t, x, u): with ``inputs="commanded"`` u is the MPC's input
    expanded to the plant samples (ZOH); with ``"rotors"``, the wrench of the rotor speeds
    the plant reports, averaged over each sample interval (trapezoid of its two ends).
    :func:`flight_rotors` gives the rotor speeds of the last flight recorded this way."""
    flight = fly(plant, mpc, reference, duration)
    per = int(round(mpc.dt / plant.sample_dt))
    n = len(flight.t) * per
    if inputs == "rotors":
        if flight.rotors_dense is None:
            raise ValueError(f"data.inputs=rotors is invalid for plant {plant.name} (it does "
                             "not report rotor speeds); allowed: commanded")
        wrench = np.asarray(rotor_wrench(flight.rotors_dense, mpc.vehicle), dtype=float)
        u_dense = 0.5 * (wrench[:-1] + wrench[1:])[:n]
    else:
        u_dense = np.repeat(flight.u, per, axis=0)[:n]
    return flight.t_dense[:n], flight.x_dense[:n], u_dense, (
        None if flight.rotors_dense is None else flight.rotors_dense[:n])


@declare(train=list_of(FLIGHT, min_length=1), validation=list_of(FLIGHT, min_length=1),
         duration=flight_duration(), inputs=one_of(*INPUT_SOURCES))
def generate(spec: DictConfig) -> pd.DataFrame:
    """Fly every circle of spec.train and spec.validation; one row per 2 ms sample."""
    vehicle = instantiate(spec.vehicle)
    plant = instantiate(spec.plant, _convert_="all")
    rows = []
    for split, flights in (("train", spec.train), ("val", spec.validation)):
        for k, f in enumerate(flights):
            reference = instantiate(spec.traj, radius=f.radius, speed=f.speed,
                                    phase=f.get("phase", spec.traj.phase), _convert_="all")
            mpc = instantiate(spec.mpc, _convert_="all")(model=NominalModel(vehicle), vehicle=vehicle)
            duration = float(f.get("duration") or spec.duration)
            log.info(f"flying {split} {reference.name} r={f.radius} m v={f.speed} m/s "
                     f"from phase {reference.phase:.2f} rad for {duration} s")
            t, x, u, rotors = record_flight(plant, mpc, reference, duration,
                                            str(spec.get("inputs", "commanded")))
            rows.append(flight_frame(f"{split}{k}_{reference.name}_r{f.radius:g}_v{f.speed:g}",
                                     split, float(f.radius), float(f.speed), t, x, u, plant,
                                     rotors))
    return pd.concat(rows, ignore_index=True)


def flight_frame(traj_id: str, split: str, radius: float, speed: float, t: np.ndarray,
                 x: np.ndarray, u: np.ndarray, plant,
                 rotors: Optional[np.ndarray] = None) -> pd.DataFrame:
    """One recorded flight as dataset rows: traj_id, split, radius (m), speed (m/s), t (K,)
    s, the states x (K, 12), inputs u (K, 4), the rotor speeds (K, 4) rad/s where the plant
    reports them (omega1..omega4, the flight-log v2 names: records.flight_log) and the
    plant's exact derivatives."""
    df = pd.DataFrame(x, columns=list(STATE_NAMES))
    for j, name in enumerate(INPUT_NAMES):
        df[name] = u[:, j]
    if rotors is not None:
        for j, name in enumerate(ROTOR_SPEEDS):
            df[name] = rotors[:, j]
    xdot = plant.xdot(x, u)
    for j, name in enumerate(STATE_NAMES):
        df[f"dx_{name}"] = xdot[:, j]
    df.insert(0, "t", t)
    df.insert(0, "speed", speed)
    df.insert(0, "radius", radius)
    df.insert(0, "split", split)
    df.insert(0, "traj_id", traj_id)
    return df


generate.plant_interfaces = ("sampled",)  # type: ignore[attr-defined]


def dataset_key(spec: DictConfig) -> str:
    """Hash of the data spec; with recorded logs (plant.flights) also of the files' bytes,
    so that an edited log is never served from the cache."""
    salt = f"data-v{DATA_VERSION}"
    flights = OmegaConf.select(spec, "plant.flights", default=None)
    if flights is not None and not OmegaConf.is_missing(spec.plant, "flights"):
        digest = hashlib.sha256()
        for f in flights:
            path = Path(str(f.get("path")))
            digest.update(path.read_bytes() if path.exists() else str(path).encode())
        salt += "-" + digest.hexdigest()[:16]
    return spec_hash(spec, salt=salt)


def save_dataset(frame: pd.DataFrame, spec: DictConfig, directory: Path,
                 layout: Layout = QUADROTOR_LAYOUT) -> Dataset:
    directory.mkdir(parents=True, exist_ok=True)
    ds = Dataset(frame, content_hash(frame), dataset_key(spec), layout)
    write_parquet(frame, directory / "data.parquet")
    meta = {"content_hash": ds.content_hash, "spec_hash": ds.spec_hash,
            "layout": layout.as_dict(),
            "spec": OmegaConf.to_container(spec, resolve=True), "rows": len(frame),
            "trajectories": sorted(frame.traj_id.unique().tolist())}
    write_json_atomic(directory / "data.json", meta)  # last: its presence means complete
    return ds


def load_dataset(directory: Path) -> Dataset:
    """Load and verify a dataset directory (data.parquet + data.json)."""
    meta_path, data_path = directory / "data.json", directory / "data.parquet"
    if not meta_path.exists() or not data_path.exists():
        raise FileNotFoundError(f"no dataset in {directory} (need data.parquet and data.json)")
    meta = json.loads(meta_path.read_text())
    frame = pd.read_parquet(data_path)
    got = content_hash(frame)
    if got != meta["content_hash"]:
        raise ValueError(f"{data_path}: content hash {got} does not match {meta['content_hash']}"
                         " in data.json (corrupted or edited file)")
    lay = layout_from_dict(meta.get("layout", QUADROTOR_LAYOUT.as_dict()))
    return Dataset(frame, got, meta["spec_hash"], lay)


def dataset_meta_path(spec: DictConfig) -> Path:
    """The metadata file (data.json) of spec's cached dataset (it may not exist yet)."""
    return cache_root() / "datasets" / dataset_key(spec) / "data.json"


def cached_content_hash(spec: DictConfig) -> str | None:
    """Content hash of the cached dataset of spec, or None when it is not cached."""
    meta = dataset_meta_path(spec)
    try:
        return json.loads(meta.read_text())["content_hash"]
    except (OSError, ValueError, KeyError):
        return None


def load_or_generate(spec: DictConfig) -> Dataset:
    """The dataset for spec from the cache, generated (with a message) when missing.

    ``spec.generator`` (a dotted function name, e.g. :func:`generate`) builds the table:
    it returns a frame, or (frame, layout) for a layout other than the 12-D quadrotor's.
    """
    directory = cache_root() / "datasets" / dataset_key(spec)
    if (directory / "data.json").exists():
        return load_dataset(directory)
    with exclusive(directory):  # concurrent workers: one generates, the others wait and load
        if (directory / "data.json").exists():
            return load_dataset(directory)
        log.info(f"dataset {dataset_key(spec)} not cached yet: generating it -> {directory}")
        from hydra.utils import get_method

        out = get_method(spec.generator)(spec)
        frame, lay = out if isinstance(out, tuple) else (out, QUADROTOR_LAYOUT)
        return save_dataset(frame, spec, directory, lay)
