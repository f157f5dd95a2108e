"""Per-job overhead of a sweep job: where the time of one closed-loop job goes.

Runs a few 20 s closed-loop jobs (nominal MPC) one after the other in this process, as a
sweep worker does (imports and compiled code warm after the first), through the real task
body and job protocol, and splits each job's wall time into: compose (Hydra), validate,
setup (building plant, reference, model, MPC), MPC (solves), plant (integration), metrics
(DTW, RMSE), records (parquet, provenance, marker) and the rest of the flight loop. The
overhead is everything but the flight and the metrics; the target is <= 50 ms median.
Not included: what a launcher adds per job around the task function (Hydra's run_job copies
and .hydra files, loky dispatch): ~0.3 s a job in the grids' sweeps here, measured as sweep
wall time against the jobs' own seconds (docs/design.md, "Per-process memos").

    python -m benchmarks.overhead [--jobs 5] [--duration 20] [model=knode ...]
"""

from __future__ import annotations

import argparse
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=5)
    parser.add_argument("--duration", type=float, default=20.0)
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


if __name__ == "__main__":
    main()
