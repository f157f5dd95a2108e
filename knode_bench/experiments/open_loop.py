"""Open-loop task: record a nominal-MPC flight on the plant, predict it with the models.

The flight and nominal's prediction of it depend on the grid cell only, not on the model or
seed: each is made once per cell and code version and read from the cache by the cell's
other jobs."""

from __future__ import annotations

import logging
from typing import Callable

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from knode_bench.evaluation.open_loop import score_models
from knode_bench.config.resolved import resolved
from knode_bench.experiments.common import build, build_model, output_dir
from knode_bench.experiments.envelope import envelope_metrics
from knode_bench.models.physical import NominalModel
from knode_bench.physics.layout import POS, VEL
from knode_bench.records.cache import cached_arrays
from knode_bench.records.provenance import config_hash, write_provenance
from knode_bench.records.tables import metrics_frame, write_parquet
from knode_bench.training.data import record_flight

log = logging.getLogger(__name__)
FLIGHT_KEYS = ("vehicle", "traj", "plant", "mpc")  # what the recorded flight depends on


def flight_spec(cfg: DictConfig) -> dict:
    """What the job's recorded flight depends on: its setup nodes, duration and the code."""
    # here, not at import: a task module must not import Hydra's core plugins before
    # Hydra scans them (its scan re-executes them; the sweeper's base class would differ)
    from knode_bench.experiments.sweeper import source_hash

    tree = resolved(cfg)
    return {**{k: tree[k] for k in FLIGHT_KEYS}, "duration": float(cfg.duration),
            "sources": source_hash()}


def recorded_flight(cfg: DictConfig, fly: Callable[[], tuple]) -> tuple:
    """(t, x, u) of the job's nominal-MPC flight: ``fly()``, once per flight setup (vehicle,
    trajectory, plant, MPC, duration) and code version; the other jobs of the same grid
    cell (every model and seed) read it from the cache (``records.cache.cached_arrays``)."""
    def make() -> dict:
        t, x, u = fly()[:3]  # (record_flight's rotor speeds are not scored)
        return {"t": t, "x": x, "u": u}

    arrays = cached_arrays("flights", flight_spec(cfg), make)
    return arrays["t"], arrays["x"], arrays["u"]


def nominal_metrics(cfg: DictConfig, score: Callable[[], dict]) -> dict[str, float]:
    """The nominal model's metrics on the job's recorded flight: ``score()``, once per
    flight, window and dtw_dt (like the flight, shared by the cell's jobs)."""
    spec = {**flight_spec(cfg), "window": cfg.window, "dtw_dt": float(cfg.dtw_dt)}

    def make() -> dict:
        metrics = score()
        return {"names": np.array(list(metrics)), "values": np.array(list(metrics.values()))}

    arrays = cached_arrays("open_loop_nominal", spec, make)
    return {str(k): float(v) for k, v in zip(arrays["names"], arrays["values"])}


def run_open_loop(cfg: DictConfig) -> dict:
    """Metrics of cfg.model and of the nominal model on one recorded flight."""
    out = output_dir(cfg)
    vehicle = build(cfg, "vehicle")
    reference = build(cfg, "traj")
    plant = build(cfg, "plant")
    model = build_model(cfg)
    nominal = NominalModel(vehicle)
    t, x, u = recorded_flight(cfg, lambda: record_flight(
        plant, build(cfg, "mpc")(model=nominal, vehicle=vehicle), reference,
        float(cfg.duration)))
    window = None if cfg.window is None else float(cfg.window)
    models = [nominal] if model.name == "nominal" else [nominal, model]
    known = {"nominal": nominal_metrics(cfg, lambda: score_models(
        [nominal], t, x, u, window, float(cfg.dtw_dt), POS)["nominal"])}
    results = score_models(models, t, x, u, window, float(cfg.dtw_dt), POS, known)
    if model.name in results:  # the recorded flight against the learned model's data
        results[model.name].update(envelope_metrics(cfg, t, x[:, VEL]))
    frames = []
    chash = config_hash(cfg)
    for name, metrics in results.items():
        ids = {"run_id": f"open_loop-{chash}", "task": "open_loop", "model": name,
               "traj": reference.name, "radius": float(cfg.radius), "speed": float(cfg.speed),
               "plant": plant.name, "seed": int(cfg.seed)}
        frames.append(metrics_frame(ids, metrics))
    table = pd.concat(frames, ignore_index=True)
    write_parquet(table, out / "metrics.parquet")
    write_provenance(out, cfg, {"window_s": window})
    for name, m in results.items():
        log.info(f"[open loop {name} {reference.name} r={cfg.radius} v={cfg.speed} window={window}] "
                 f"dtw_3d={m['dtw_3d']:.4f} ({m['dtw_3d_vs_nominal']:.3f} x nominal) "
                 f"rmse={m['rmse']:.4f} m")
    return {"out_dir": out, "metrics": results}
