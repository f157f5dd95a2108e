"""Multi-step task: predict a plant's recorded test flights h = 1...H samples ahead.

The task asks the plant for its test logs (the ``rotor_logs`` interface: real flights), or,
on a ``sampled`` plant (the simulator), flies one nominal-MPC flight along cfg.traj and
logs it the same way (:func:`simulated_log`), so simulated and real flights share one
protocol. It rolls cfg.model open loop on the recorded rotor speeds from every
valid start (evaluation.multistep) and writes:

* metrics.parquet: per flight (``traj`` = its stem) and pooled over the test flights
  (``traj`` = "all"), rows mae_<error> and rmse_<error> for every horizon h (column
  ``horizon``, steps), and mae_<error>_sum (summed over h = 1...H; horizon empty). The
  pooled MAE at h = 1, 10, H and summed carries a block-bootstrap 95 % interval (columns
  ``lo``, ``hi``; resampling the test flights, then blocks of 50 start points).
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from knode_bench.evaluation.multistep import ERRORS, block_bootstrap, flight_errors, summary
from knode_bench.experiments.common import build, build_model, output_dir
from knode_bench.models.multistep import DynamicsPredictor
from knode_bench.records.provenance import config_hash, write_provenance
from knode_bench.records.tables import METRIC_COLUMNS, write_parquet

log = logging.getLogger(__name__)
REPORTED = (1, 10)  # horizons (steps) of the published table, besides H


def _rows(ids: dict, traj: str, err: dict, horizon: int) -> list[dict]:
    rows = []
    for name, curve in summary(err).items():
        rows += [{**ids, "traj": traj, "metric": name, "value": float(v), "horizon": h + 1}
                 for h, v in enumerate(curve)]
        if name.startswith("mae_"):
            rows.append({**ids, "traj": traj, "metric": f"{name}_sum",
                         "value": float(curve.sum()), "horizon": None})
    return rows


def _with_intervals(table: pd.DataFrame, intervals: pd.DataFrame) -> pd.DataFrame:
    """The pooled rows of ``table`` with the bootstrap's lo/hi (a sum: horizon -1)."""
    table = table.copy()
    table["horizon"] = table["horizon"].astype("Int64")
    table["lo"] = table["hi"] = np.nan
    for r in intervals.itertuples():
        pick = (table.traj == "all") & (
            (table.metric == f"{r.metric}_sum") if r.horizon == -1 else
            ((table.metric == r.metric) & (table.horizon == r.horizon)))
        table.loc[pick, ["lo", "hi"]] = [r.lo, r.hi]
    return table


def simulated_log(cfg: DictConfig, plant) -> tuple[str, pd.DataFrame]:
    """A sampled plant's flight as a flight log v2: nominal MPC along cfg.traj for
    cfg.duration s, the states every cfg.log_dt s (Z-X-Y Euler angles as unit quaternions),
    the rotor speeds from the held inputs through the inverse of the vehicle's mixer.
    Returns (the flight's name: trajectory, radius, speed; the log)."""
    from scipy.spatial.transform import Rotation

    from knode_bench.models.physical import NominalModel
    from knode_bench.physics.layout import QUATERNION_LAYOUT
    from knode_bench.physics.ops import NUMPY
    from knode_bench.physics.rotations import rotation_body_to_world
    from knode_bench.records.flight_log import ROTOR_SPEEDS
    from knode_bench.training.data import record_flight

    vehicle = build(cfg, "vehicle")
    mpc = build(cfg, "mpc")(model=NominalModel(vehicle), vehicle=vehicle)
    reference = build(cfg, "traj")
    t, x, u, _ = record_flight(plant, mpc, reference, float(cfg.duration))
    every = max(1, int(round(float(cfg.log_dt) / plant.sample_dt)))
    t, x, u = t[::every], x[::every], u[::every]
    R = np.array(rotation_body_to_world(NUMPY, x[:, 6], x[:, 7], x[:, 8]), float)
    quat = Rotation.from_matrix(np.moveaxis(R, [0, 1], [-2, -1])).as_quat()  # scalar last
    forces = np.linalg.solve(vehicle.mixing, u.T).T  # (N, 4) N per rotor
    omega = np.sqrt(np.clip(forces, 0.0, None) / vehicle.k_thrust)
    frame = pd.DataFrame(np.hstack([x[:, :6], quat, x[:, 9:12], omega]),
                         columns=[*QUATERNION_LAYOUT.state, *ROTOR_SPEEDS])
    frame.insert(0, "t", t - t[0])
    return f"{reference.name}_r{float(cfg.radius):g}_v{float(cfg.speed):g}", frame


def run_multistep(cfg: DictConfig) -> dict:
    """Metrics of cfg.model predicting the plant's test flights (see the module text)."""
    out = output_dir(cfg)
    plant = build(cfg, "plant")
    model = build_model(cfg)
    if not hasattr(model, "predict"):  # a dynamics model (a KNODE on the real flights)
        model = DynamicsPredictor(model, model.vehicle)
    horizon = int(cfg.horizon)
    ids = {"run_id": f"multistep-{config_hash(cfg)}", "task": "multistep", "model": model.name,
           "radius": float("nan"), "speed": float("nan"), "plant": plant.name,
           "seed": int(cfg.seed), "split": str(cfg.split)}
    per_flight, rows = {}, []
    if getattr(plant, "interface", "") == "sampled":  # a simulated flight, the same protocol
        name, flight = simulated_log(cfg, plant)
        logs = [("test", {"traj_id": name}, flight)]
    else:
        logs = plant.test_logs() if cfg.split == "test" else [
            (split, meta, log) for split, meta, log in plant.logs() if split == "val"]
    for _, meta, flight in logs:
        err = flight_errors(model, flight, horizon)
        per_flight[meta["traj_id"]] = err
        rows += _rows(ids, meta["traj_id"], err, horizon)
        # the data's own floor at h = 1: a recorded position step minus v dt [m]
        x = flight[["x", "y", "z"]].to_numpy(float)
        v = flight[["vx", "vy", "vz"]].to_numpy(float)
        dt = np.diff(flight["t"].to_numpy(float))[:, None]
        rows.append({**ids, "traj": meta["traj_id"], "metric": "data_step_residual",
                     "value": float(np.linalg.norm(np.diff(x, axis=0) - v[:-1] * dt,
                                                   axis=1).mean()), "horizon": None})
    if hasattr(plant, "data_facts"):  # aggregates of the import and fits, per flight
        vehicle = build(cfg, "vehicle")
        rows += [{**ids, **{k: v for k, v in r.items() if k != "split"}, "horizon": None}
                 for r in plant.data_facts(vehicle)]
        rows += [{**ids, "traj": "vehicle", "metric": f"data_vehicle_{k}", "value": float(v),
                  "horizon": None} for k, v in (("k_thrust", vehicle.k_thrust),
                                                ("Jzz", vehicle.Jzz))]
    pooled = {m: np.concatenate([e[m] for e in per_flight.values()]) for m in ERRORS}
    rows += _rows(ids, "all", pooled, horizon)
    table = pd.DataFrame(rows, columns=[*METRIC_COLUMNS, "horizon", "split"])
    rng = np.random.default_rng(int(cfg.seed))
    shown = sorted({h for h in (*REPORTED, horizon) if h <= horizon})
    intervals = block_bootstrap(per_flight, shown, int(cfg.bootstrap), rng)
    table = _with_intervals(table, intervals)
    write_parquet(table, out / "metrics.parquet")
    starts = {k: int(next(iter(v.values())).shape[0]) for k, v in per_flight.items()}
    write_provenance(out, cfg, {"start_points": starts})
    head = intervals[intervals.horizon == horizon].set_index("metric")["estimate"]
    log.info(f"[multistep {model.name} on {plant.name}: {len(per_flight)} {cfg.split} flights, "
             f"{sum(starts.values())} starts] MAE at h={horizon}: "
             + ", ".join(f"{m} {head[f'mae_{m}']:.4f}" for m in ERRORS))
    return {"out_dir": out, "metrics": table, "intervals": intervals}
