"""Closed-loop tracking task: fly one reference with one MPC on one plant; write records."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from knode_bench.evaluation.closed_loop import Flight, fly
from knode_bench.evaluation.metrics import (derivative_errors, event_metrics, solver_metrics,
                                            tracking_metrics)
from knode_bench.experiments.common import build, build_model, output_dir
from knode_bench.experiments.envelope import envelope_metrics
from knode_bench.records.progress import Progress
from knode_bench.physics.layout import INPUT_NAMES, OMEGA, STATE_NAMES, VEL
from knode_bench.plants.events import EventPlant
from knode_bench.records.provenance import config_hash, write_provenance
from knode_bench.records.rerun_log import save_flight_recording
from knode_bench.records.tables import metrics_frame, write_parquet

log = logging.getLogger(__name__)
# one row per online update (training.online.OnlineLearner.log)
UPDATE_COLUMNS = ["t", "pairs", "loss_before", "loss_after", "compute_s", "usable_at"]


def steps_frame(flight: Flight, ids: dict) -> pd.DataFrame:
    """One row per control step: t, state, reference state, input, solver record."""
    data = {"run_id": ids["run_id"], "seed": ids["seed"], "t": flight.t}
    for j, name in enumerate(STATE_NAMES):
        data[name] = flight.x[:, j]
    for j, name in enumerate(STATE_NAMES):
        data[f"ref_{name}"] = flight.xref[:, j]
    for j, name in enumerate(INPUT_NAMES):
        data[name] = flight.u[:, j]
    data.update(solve_time_ms=1e3 * flight.solve_time, iterations=flight.iterations,
                status=flight.status.astype(str), success=flight.success,
                fallback=flight.fallback)
    return pd.DataFrame(data)


def run_closed_loop(cfg: DictConfig) -> dict:
    """Run the task described by cfg; returns {'out_dir', 'metrics', 'run_id'}."""
    out = output_dir(cfg)
    vehicle = build(cfg, "vehicle")
    reference = build(cfg, "traj")
    plant = build(cfg, "plant")
    if cfg.get("event") is not None:  # the plant changes in flight (conf/event/)
        plant = EventPlant(plant, build(cfg, "event"))
    model = build_model(cfg)
    mpc = build(cfg, "mpc")(model=model, vehicle=vehicle)
    chash = config_hash(cfg)
    ids = {"run_id": f"{cfg.task}-{chash}", "task": cfg.task, "model": model.name,
           "traj": reference.name, "radius": float(cfg.radius), "speed": float(cfg.speed),
           "plant": plant.name, "seed": int(cfg.seed)}
    label = f"{model.name}/{reference.name} r={cfg.radius} v={cfg.speed}"
    # an online model refines itself in flight (training.online); others fly as built
    make_adapter = getattr(model, "adapter", None)
    adapter = make_adapter(plant.sample_dt) if make_adapter is not None else None
    flight = fly(plant, mpc, reference, float(cfg.duration),
                 progress=Progress(label, bool(cfg.progress)), adapter=adapter)
    metrics = tracking_metrics(flight.t_dense, flight.x_dense[:, :3], flight.pos_ref_dense,
                               float(cfg.dtw_dt))
    metrics.update(solver_metrics(flight.solve_time, flight.success))
    metrics.update(fallback_steps=float(flight.fallback.sum()), diverged=float(flight.diverged),
                   realtime_factor=float(flight.t_dense[-1] / flight.wall_time))
    metrics.update(envelope_metrics(cfg, flight.t_dense, flight.x_dense[:, VEL]))
    # a simulated plant knows its derivative; an online model's changes during the flight
    true_xdot = getattr(plant, "xdot", None)
    if true_xdot is not None and adapter is None and len(flight.u):
        xs = flight.x[: len(flight.u)]
        metrics.update(derivative_errors(model.xdot(xs, flight.u), true_xdot(xs, flight.u),
                                         VEL, OMEGA))
    if isinstance(plant, EventPlant):
        err = np.linalg.norm(flight.x[:, :3] - flight.xref[:, :3], axis=1)
        metrics.update(event_metrics(flight.t, err, plant.event_time))
    if adapter is not None:
        updates = pd.DataFrame(adapter.log, columns=UPDATE_COLUMNS)
        metrics.update(online_updates=float(len(updates)),
                       update_ms_median=float(1e3 * updates["compute_s"].median())
                       if len(updates) else float("nan"))
        write_parquet(updates.assign(run_id=ids["run_id"], seed=ids["seed"]),
                      out / "updates.parquet")
    if getattr(model, "train_seconds", None) is not None:
        metrics["train_seconds"] = float(model.train_seconds)  # s (Table I)
    write_parquet(steps_frame(flight, ids), out / "steps.parquet")
    write_parquet(metrics_frame(ids, metrics), out / "metrics.parquet")
    if cfg.rrd:
        save_flight_recording(out / "run.rrd", ids["run_id"], flight.t_dense,
                              flight.x_dense[:, :3], flight.pos_ref_dense, flight.t, flight.u,
                              1e3 * flight.solve_time)
    write_provenance(out, cfg, {"run_id": ids["run_id"], "solver": mpc.solver.name})
    log.info(f"[{label}] dtw_3d={metrics['dtw_3d']:.3f} rmse={metrics['rmse']:.4f} m "
          f"max={metrics['max_error']:.4f} m solve median={metrics['solve_ms_median']:.3f} ms "
          f"failed={int(metrics['failed_solves'])} x{metrics['realtime_factor']:.0f} real time "
          f"-> {Path(out)}")
    return {"out_dir": out, "metrics": metrics, "run_id": ids["run_id"]}
