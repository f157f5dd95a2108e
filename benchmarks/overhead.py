"""Per-job overhead of a sweep job: where the time of one closed-loop job goes.

Runs a few 20 s closed-loop jobs (nominal MPC) one after the other in this process, as a
sweep worker does (imports and compiled code warm after the first), through the real task
body and job protocol, and splits each job's wall time into: compose (Hydra), validate,
setup (building plant, reference, model, MPC), MPC (solves), plant (integration), metrics
(DTW, RMSE), records (parquet, provenance, marker) and the rest of the flight loop. The
overhead is everything but the flight and the metrics; the target is <= 50 ms median.

``--sweep N`` then measures what a launcher adds per job around the task function (loky
dispatch, composition, Hydra's run_job copies and .hydra files): the same sweep of N short
nominal jobs, in a fresh directory, on the grids' launcher (``joblib_batched``) and on
Hydra's own joblib launcher, each in its own process; per job, (sweep time x workers - the
jobs' own seconds) / N, the sweep time running from the sweep's start (sweep.json) to the
last job's marker.

    python -m benchmarks.overhead [--jobs 5] [--duration 20] [--sweep 48] [model=knode ...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

import numpy as np
from hydra import compose, initialize_config_dir

from knode_bench.config import CONF_DIR
from knode_bench.config.loader import memoise_compose
from knode_bench.config.schema import register_configs
from knode_bench.control.mpc import MPC
from knode_bench.experiments import closed_loop as task
from knode_bench.experiments import jobs
from knode_bench.plants.sim import SimulatedPlant

TARGET_MS = 50.0  # ms per job, everything but the flight and the metrics


class Clock:
    """Accumulates wall time per named part."""

    def __init__(self) -> None:
        self.parts: dict[str, float] = {}

    def add(self, part: str, seconds: float) -> None:
        self.parts[part] = self.parts.get(part, 0.0) + seconds

    def wrap(self, part: str, fn: Callable) -> Callable:
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.add(part, time.perf_counter() - t0)

        return timed


@contextmanager
def instrumented(clock: Clock):
    """Time the parts of a job by wrapping the functions the task body calls."""
    patches = [(SimulatedPlant, "advance", "plant"), (MPC, "step", "mpc"),
               (task, "tracking_metrics", "metrics"), (task, "solver_metrics", "metrics"),
               (task, "write_parquet", "records"), (task, "write_provenance", "records"),
               (jobs, "write_json_atomic", "records"), (jobs, "git_commit", "records"),
               (task, "build", "setup"), (MPC, "__init__", "setup"),
               (jobs, "prepare", "validate")]
    saved = [(obj, name, getattr(obj, name)) for obj, name, _ in patches]
    try:
        for obj, name, part in patches:
            setattr(obj, name, clock.wrap(part, getattr(obj, name)))
        yield
    finally:
        for obj, name, fn in saved:
            setattr(obj, name, fn)


def one_job(overrides: list[str], out: Path) -> dict[str, float]:
    clock = Clock()
    start = time.perf_counter()
    t0 = time.perf_counter()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        memoise_compose()  # as in a sweep: the skipping sweeper hands workers this loader
        cfg = compose(config_name="closed_loop", overrides=[*overrides, f"output_dir={out}",
                                                             "rrd=false", "progress=false"])
    clock.add("compose", time.perf_counter() - t0)
    with instrumented(clock):
        result = jobs.run_job(cfg, task.run_closed_loop, skip_done=False)
    assert result["status"] == "ok"
    total = time.perf_counter() - start
    parts = dict(clock.parts)
    inner = sum(parts.get(k, 0.0) for k in ("compose", "validate", "setup", "mpc", "plant",
                                            "metrics", "records"))
    parts["loop"] = total - inner  # reference sampling, bookkeeping of the flight loop
    parts["total"] = total
    parts["overhead"] = sum(parts.get(k, 0.0) for k in ("compose", "validate", "setup",
                                                         "records"))
    return parts


SWEEP_LAUNCHERS = {"grids' (joblib_batched)": "joblib_batched", "Hydra's joblib": "joblib"}
WORKERS = 2  # loky workers of the measured sweeps


def sweep_overhead(launcher: str, n_jobs: int, root: Path) -> float:
    """Seconds per job a sweep of ``n_jobs`` short nominal flights spends outside its jobs'
    own seconds (module doc), on ``hydra/launcher=<launcher>``."""
    import pandas as pd

    radii = ",".join(str(2 + k % 6) for k in range(6))
    seeds = ",".join(str(k) for k in range(max(1, -(-n_jobs // 6))))
    cmd = [sys.executable, "-m", "tasks.closed_loop", "-m", "model=nominal", "traj=circle",
           f"radius={radii}", f"seed={seeds}", "duration=2.0", "rrd=false", "progress=false",
           f"hydra/launcher={launcher}", f"hydra.launcher.n_jobs={WORKERS}",
           f"hydra.sweep.dir={root}", "hydra.sweep.subdir=${hydra.job.override_dirname}",
           "hydra/sweeper=skipping"]
    subprocess.run(cmd, check=True, capture_output=True, cwd=Path(__file__).resolve().parents[1],
                   env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"})
    started = json.loads((root / "sweep.json").read_text())["started"]
    markers = list(root.glob("*/job.json"))
    ended = max(p.stat().st_mtime for p in markers)
    own = float(pd.read_parquet(root / "jobs.parquet")["seconds"].sum())
    return ((ended - started) * WORKERS - own) / len(markers)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=5)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--sweep", type=int, default=48,
                        help="jobs of the launcher comparison (0: skip it)")
    parser.add_argument("overrides", nargs="*",
                        help="more overrides of every job, e.g. model=knode (trains it once "
                             "into the model cache when it is not there)")
    args = parser.parse_args()
    register_configs()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.jobs + 1):  # job 0 warms imports, numba and the compiled MPC
            parts = one_job([f"duration={args.duration}", f"radius={3 + k % 3}", *args.overrides],
                            Path(tmp) / f"job{k}")
            if k:
                rows.append(parts)
    keys = ("compose", "validate", "setup", "records", "overhead", "mpc", "plant", "loop",
            "metrics", "total")
    what = " ".join(args.overrides) or "model=nominal"
    print(f"per-job time, closed loop, {what}, {args.duration:g} s flight, median over "
          f"{len(rows)} warm jobs in one process [ms]:")
    med = {k: 1e3 * float(np.median([r.get(k, 0.0) for r in rows])) for k in keys}
    for k in keys:
        print(f"  {k:9s} {med[k]:9.1f}")
    print("targets")
    print(f"  per-job overhead (compose + validate + setup + records) <= {TARGET_MS:g} ms: "
          f"{med['overhead']:.1f} ms ({'PASS' if med['overhead'] <= TARGET_MS else 'FAIL'})")
    if args.sweep > 0:
        with tempfile.TemporaryDirectory() as tmp:
            out = {name: sweep_overhead(launcher, args.sweep, Path(tmp) / launcher)
                   for name, launcher in SWEEP_LAUNCHERS.items()}
        print(f"launcher time per job outside the job, a {args.sweep}-job sweep of 2 s nominal "
              f"flights on {WORKERS} workers (first compositions and imports included) [ms]:")
        for name, sec in out.items():
            print(f"  {name:26s} {1e3 * sec:7.0f}")
        ours, theirs = out.values()
        print(f"  ratio grids' / Hydra's   {ours / theirs:7.2f}")


if __name__ == "__main__":
    main()
