"""make bench: the plant integrator's speed-up and the cost of runtime MLP weights.

1. Plant: the same 20 s closed-loop flight (nominal RTI-MPC, 5 m lemniscate at 1.5 m/s, drag
   plant) with ``plant.integrator=scipy`` (``solve_ivp``, a Python right-hand side) and the
   compiled RK45; prints the time spent in the plant per flight, the speed-up, the
   right-hand-side evaluations and the largest position difference (target <= 1e-6 m).
2. KNODE kernel: KNODE-MPC (the ``model=knode`` architecture) with the MLP weights as a
   runtime input of the compiled Riccati step against weights compiled in as literals (the
   kernel before): median solve time per step of flights flown in back-to-back pairs, the
   extra cost the median of the pairs' ratios (a shared machine's load moves both flights
   of a pair alike; target: <= 10 % extra), and how many libraries three models with
   different weights compile to.

    python -m benchmarks.speedups [--duration 20] [--repeats 3] [--pairs 7]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from hydra.core.utils import env_override

from knode_bench import codegen
from knode_bench.control.mpc import MPC
from knode_bench.control.solvers import RTISolver
from knode_bench.evaluation.closed_loop import fly
from knode_bench.models import NominalModel
from knode_bench.models.residual import KNODEModel, ResidualSpec
from knode_bench.physics.params import DragParams, VehicleParams
from knode_bench.plants import SimulatedPlant
from knode_bench.trajectories import Circle, Lemniscate

POSITION_TOL_M = 1e-6  # m, compiled vs solve_ivp over a whole flight
KERNEL_EXTRA = 0.10  # at most 10 % extra solve time for runtime weights


class TimedPlant(SimulatedPlant):
    """The simulated plant, timing its own integration (s, summed over advance calls)."""

    seconds = 0.0

    def advance(self, *args, **kwargs):
        t0 = time.perf_counter()
        try:
            return super().advance(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t0


def bench_plant(duration: float, repeats: int) -> None:
    vehicle = VehicleParams()
    runs: dict[str, list] = {"scipy": [], "compiled": []}
    for _ in range(repeats):
        for integrator in runs:
            plant = TimedPlant(vehicle, DragParams(), integrator=integrator)
            flight = fly(plant, MPC(NominalModel(vehicle), vehicle, RTISolver()),
                         Lemniscate(5.0, 1.5), duration)
            runs[integrator].append((plant.seconds, flight))
    sec = {k: float(np.median([s for s, _ in v])) for k, v in runs.items()}
    a, b = runs["compiled"][0][1], runs["scipy"][0][1]
    diff = float(np.abs(a.x_dense[:, :3] - b.x_dense[:, :3]).max())
    n_seg = len(a.t)
    print(f"plant integration, {duration:g} s closed-loop flight ({n_seg} segments of "
          f"{1e3 * (a.t[1] - a.t[0]):.0f} ms, 2 ms samples), median of {repeats} [ms per flight]:")
    print(f"  solve_ivp (Python right-hand side) {1e3 * sec['scipy']:9.1f}")
    print(f"  compiled RK45 (generated C)        {1e3 * sec['compiled']:9.1f}")
    print("targets")
    print(f"  plant integrator speed-up over solve_ivp: {sec['scipy'] / sec['compiled']:.1f}x")
    print(f"  max position difference over the flight <= {POSITION_TOL_M:g} m: {diff:.2e} m "
          f"({'PASS' if diff <= POSITION_TOL_M else 'FAIL'})")


def knode_like(seed: int, vehicle: VehicleParams) -> KNODEModel:
    """A KNODE of model=knode's architecture (vx, vy, vz -> 64 -> 16 -> 3) with random
    weights of a trained model's size (no training needed for a timing)."""
    rng = np.random.default_rng(seed)
    dims = [3, 64, 16, 3]
    layers = [(0.5 * rng.normal(size=(o, i)) / np.sqrt(i), 0.1 * rng.normal(size=o))
              for i, o in zip(dims[:-1], dims[1:])]
    spec = ResidualSpec(("vx", "vy", "vz"), ("vx", "vy", "vz"), 0.1 * rng.normal(size=3),
                        rng.uniform(0.5, 1.5, 3), rng.uniform(0.05, 0.2, 3))
    return KNODEModel(vehicle, spec, layers)


def bench_kernel(duration: float, pairs: int) -> None:
    vehicle = VehicleParams()
    model = knode_like(0, vehicle)
    med: dict[str, list] = {"literal": [], "runtime": []}
    for _ in range(pairs):  # a pair of flights back to back: the host's drift is shared
        for kind in med:
            mpc = MPC(model, vehicle, RTISolver(kernel_weights=kind))
            flight = fly(SimulatedPlant(vehicle, DragParams()), mpc, Circle(4.0, 1.0), duration)
            med[kind].append(1e3 * float(np.median(flight.solve_time)))
    lit, run = float(np.median(med["literal"])), float(np.median(med["runtime"]))
    ratios = np.asarray(med["runtime"]) / np.asarray(med["literal"])
    # an empty model and code cache (an empty KNODE_BENCH_CODE_CACHE: the code cache under
    # the model cache); the two variables restored after, as Hydra restores a job's env_set
    with tempfile.TemporaryDirectory() as tmp, env_override(
            {"KNODE_BENCH_CACHE": tmp, "KNODE_BENCH_CODE_CACHE": ""}):
        libraries = {}
        for kind in ("runtime", "literal"):
            before = set(Path(tmp).rglob("*.so"))
            t0 = time.perf_counter()
            for seed in range(3):
                MPC(knode_like(seed, vehicle), vehicle, RTISolver(kernel_weights=kind))
            libraries[kind] = (len(set(Path(tmp).rglob("*.so")) - before),
                               time.perf_counter() - t0)
    print(f"\nKNODE-MPC (3-64-16-3 MLP residual), {duration:g} s flights, median solve per step "
          f"of each of {pairs} back-to-back pairs of flights, median over the pairs [ms]:")
    print(f"  weights compiled in (literal)  {lit:7.3f}")
    print(f"  weights as a runtime input     {run:7.3f}")
    print(f"  3 models of one architecture, empty code cache: runtime weights build "
          f"{libraries['runtime'][0]} libraries in {libraries['runtime'][1]:.1f} s, literal "
          f"weights {libraries['literal'][0]} in {libraries['literal'][1]:.1f} s")
    print("targets")
    extra = float(np.median(ratios)) - 1.0  # within pairs: a busy host slows both alike
    lo, hi = np.percentile(ratios, [25, 75]) - 1.0
    print(f"  runtime weights cost <= {100 * KERNEL_EXTRA:.0f} % extra solve time: "
          f"{100 * extra:+.1f} % (median of the pairs' ratios; quartiles {100 * lo:+.1f} to "
          f"{100 * hi:+.1f} %) ({'PASS' if extra <= KERNEL_EXTRA else 'FAIL'})")
    ok = libraries["runtime"][0] <= 2  # the MLP kernel and the Riccati step
    print(f"  one library per architecture (not per model): {libraries['runtime'][0]} for 3 "
          f"models ({'PASS' if ok else 'FAIL'})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="flight length, s")
    parser.add_argument("--repeats", type=int, default=3, help="plant flights per integrator")
    parser.add_argument("--pairs", type=int, default=7,
                        help="back-to-back pairs of KNODE-MPC flights (literal, runtime weights)")
    args = parser.parse_args()
    if not codegen.can_compile():
        print("no C compiler: the compiled plant and kernel are not available here")
        return
    bench_plant(args.duration, args.repeats)
    bench_kernel(args.duration, args.pairs)


if __name__ == "__main__":
    main()
