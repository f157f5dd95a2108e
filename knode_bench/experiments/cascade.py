"""Cascade tasks (physical-experiment analog): closed-loop flights and open-loop prediction.

``run_cascade``: one flight of cfg.model's MPC over the geometric controller on the plant
(RotorPy), noise seed cfg.seed; writes the flight log (schema of cascade/logs.py plus the
simulator's truth and solver records), metrics (planar/3-D DTW of the true path against the
reference, RMSE, solve times) and optionally run.rrd.
``run_cascade_open_loop``: the plant's test logs (a nominal-MPC flight on RotorPy, or the
``test`` logs of plant=recorded) predicted by cfg.model and by the nominal model.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from knode_bench.evaluation.cascade import fly_cascade
from knode_bench.evaluation.metrics import solver_metrics, tracking_metrics
from knode_bench.evaluation.open_loop import score_models
from knode_bench.experiments.common import build, build_model, output_dir
from knode_bench.models.physical import TranslationalModel
from knode_bench.physics.layout import T_POS, T_VEL
from knode_bench.records import flight_log as logs
from knode_bench.records.progress import Progress
from knode_bench.records.provenance import config_hash, write_provenance
from knode_bench.records.rerun_log import save_flight_recording
from knode_bench.records.tables import metrics_frame, write_parquet
from knode_bench.training.cascade_data import log_to_samples, test_logs
from knode_bench.training.data import load_or_generate

log = logging.getLogger(__name__)


def _ids(cfg: DictConfig, model_name: str, plant_name: str, traj: str) -> dict:
    return {"run_id": f"{cfg.task}-{config_hash(cfg)}", "task": str(cfg.task),
            "model": model_name, "traj": traj, "radius": float(cfg.radius),
            "speed": float(cfg.speed), "plant": plant_name, "seed": int(cfg.seed)}


DEFAULT_FILTER = {"cutoff_hz": 5.0, "order": 5}  # Hz, 1: a model without a data filter


def log_samples(data, lg: pd.DataFrame, source: str, latency_frames: int = 0) -> pd.DataFrame:
    """A flight log's samples as the model's data spec ``data`` builds its training samples
    (velocity source and low-pass filter; the default filter without a spec)."""
    data = data or {}
    filt = data.get("filter") or DEFAULT_FILTER
    return log_to_samples(lg, str(data.get("velocity", "from_positions")),
                          float(filt["cutoff_hz"]), int(filt["order"]), source, latency_frames)


COVERAGE_STD = 1.0  # training-data standard deviations: a flown sample farther is uncovered
SCALE_FLOOR = 0.1  # 1: a column's scale is at least this share of its kind's largest std


def _scales(train: pd.DataFrame) -> np.ndarray:
    """Per column, its standard deviation over the training samples, but at least
    SCALE_FLOOR of the largest among the columns of the same kind (positions x, y, z;
    velocities v*; commands a*): a column the data barely vary (the height) would otherwise
    call every flown sample uncovered."""
    std = train.std().to_numpy(float)
    kinds = ["pos" if c in ("x", "y", "z") else c[0] for c in train.columns]
    top = {k: max(sd for sd, kk in zip(std, kinds) if kk == k) for k in set(kinds)}
    return np.maximum(std, [SCALE_FLOOR * top[k] + 1e-12 for k in kinds])


def residual_fit(cfg: DictConfig, model, lg: pd.DataFrame) -> dict[str, float]:
    """Where a learned model may be trusted, on the states it flew (#15): the RMS error
    (m/s^2) of its velocity derivative and of the nominal model's against the flight's own
    (from the logged positions, filtered as its training data, each pose paired with the
    command it answered by this flight's mocap latency), and how far those states
    lie from its training data: per flown sample, the distance to the nearest training
    sample in the model's inputs, each scaled by its training standard deviation
    (:func:`_scales`); median, and the share farther than COVERAGE_STD. {} for a model
    without data."""
    from scipy.spatial import cKDTree

    data = cfg.model.get("data")
    if data is None or getattr(model, "spec", None) is None:
        return {}
    dataset = load_or_generate(data)
    # each pose paired with its command by this flight's latency, not the data's
    s = log_samples(data, lg, "flight", int(cfg.mocap.latency_frames))
    lay = dataset.layout
    x, u = s[list(lay.state)].to_numpy(), s[list(lay.inputs)].to_numpy()
    vdot = np.gradient(x[:, T_VEL], s["t"].to_numpy(), axis=0)
    nominal = TranslationalModel()
    err = {name: np.linalg.norm(vdot - m.xdot(x, u)[:, T_VEL], axis=1)
           for name, m in (("model", model), ("nominal", nominal))}
    train = dataset.frame[dataset.frame.split == "train"]
    cols = [c for c in model.spec.inputs if c in train.columns]
    scale = _scales(train[cols])
    dist, _ = cKDTree(train[cols].to_numpy() / scale).query(s[cols].to_numpy() / scale)
    return {"residual_rmse": float(np.sqrt(np.mean(err["model"] ** 2))),
            "nominal_residual_rmse": float(np.sqrt(np.mean(err["nominal"] ** 2))),
            "coverage_distance": float(np.median(dist)),
            "uncovered_share": float(np.mean(dist > COVERAGE_STD))}


def run_cascade(cfg: DictConfig) -> dict:
    """Fly one scenario with one framework; returns {'out_dir', 'metrics', 'run_id'}."""
    out = output_dir(cfg)
    plant = build(cfg, "plant")
    vehicle = build(cfg, "vehicle")
    mocap = build(cfg, "mocap")
    reference = build(cfg, "traj")
    model = build_model(cfg)
    mpc = build(cfg, "mpc")(model=model, vehicle=vehicle)
    ids = _ids(cfg, model.name, plant.name, reference.name)
    label = f"{model.name}-MPC {cfg.scenario} r={cfg.radius} v={cfg.speed} seed={cfg.seed}"
    flight = fly_cascade(plant, mocap, mpc, reference, float(cfg.duration),
                         np.random.default_rng(int(cfg.seed)),
                         progress=Progress(label, bool(cfg.progress)))
    lg = flight.log
    metrics = tracking_metrics(flight.t_dense, flight.pos_dense, flight.pos_ref_dense,
                               float(cfg.dtw_dt))
    metrics.update(solver_metrics(1e-3 * lg.solve_time_ms.to_numpy(), lg.success.to_numpy()))
    metrics.update(fallback_steps=float(lg.fallback.sum()), diverged=float(flight.diverged),
                   realtime_factor=float(flight.t_dense[-1] / flight.wall_time))
    if getattr(model, "train_seconds", None) is not None:
        metrics["train_seconds"] = float(model.train_seconds)
    metrics.update(residual_fit(cfg, model, lg))
    run = getattr(plant, "run", None)  # a lab's run conditions, drawn from the run's seed
    if run is not None:
        metrics.update(lab_thrust0=float(run.thrust0),
                       lab_gust_amplitude=float(run.gust_amplitude))
    table = metrics_frame(ids, metrics)
    table["scenario"] = str(cfg.scenario)
    logs.write_log(lg.assign(run_id=ids["run_id"], seed=ids["seed"]), out / "flight_log.parquet")
    write_parquet(table, out / "metrics.parquet")
    if cfg.rrd:
        save_flight_recording(out / "run.rrd", ids["run_id"], flight.t_dense, flight.pos_dense,
                              flight.pos_ref_dense, lg.t.to_numpy(),
                              lg[list(logs.COMMAND)].to_numpy(), lg.solve_time_ms.to_numpy(),
                              input_names=("ax_mps2", "ay_mps2", "az_mps2"))
    write_provenance(out, cfg, {"run_id": ids["run_id"], "solver": mpc.solver.name,
                                "plant": plant.describe()})
    log.info(f"[{label}] dtw_planar={metrics['dtw_planar']:.4f} rmse={metrics['rmse']:.4f} m "
             f"solve median={metrics['solve_ms_median']:.3f} ms "
             f"failed={int(metrics['failed_solves'])} diverged={flight.diverged} -> {Path(out)}")
    return {"out_dir": out, "metrics": metrics, "run_id": ids["run_id"]}


def run_cascade_open_loop(cfg: DictConfig) -> dict:
    """Predict the plant's test logs with cfg.model and the nominal model, window by window."""
    out = output_dir(cfg)
    plant = build(cfg, "plant")
    vehicle = build(cfg, "vehicle")
    model = build_model(cfg)
    nominal = TranslationalModel(vehicle)
    models = [nominal] if model.name == "nominal" else [nominal, model]
    window = None if cfg.window is None else float(cfg.window)
    frames = []
    for split, meta, lg in test_logs(plant, cfg):
        s = log_samples(cfg.model.get("data"), lg, meta["traj_id"])
        t = s.t.to_numpy()
        x = s[list(nominal.layout.state)].to_numpy()
        u = s[list(nominal.layout.inputs)].to_numpy()
        results = score_models(models, t, x, u, window, float(cfg.dtw_dt), T_POS)
        for name, metrics in results.items():
            ids = _ids(cfg, name, plant.name, meta["traj_id"])
            ids.update(radius=float(meta["radius"]), speed=float(meta["speed"]))
            table = metrics_frame(ids, metrics)
            table["log"] = meta["traj_id"]
            frames.append(table)
            log.info(f"[open loop {name} {meta['traj_id']} window={window}] dtw_3d="
                     f"{metrics['dtw_3d']:.4f} ({metrics['dtw_3d_vs_nominal']:.3f} x nominal)")
    table = pd.concat(frames, ignore_index=True)
    write_parquet(table, out / "metrics.parquet")
    write_provenance(out, cfg, {"window_s": window})
    return {"out_dir": out, "metrics": table}
