"""make bench: MPC solve time per step and closed-loop speed, with the targets they answer.

Flies the default 20 s closed-loop case (4 m circle, 1 m/s, drag plant, nominal model)
with each solver scheme and prints median/p99 solve time, the real-time factor and the
tracking error, next to the exact NLP (ipopt) as the accuracy reference.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate

from knode_bench.experiments.common import build

from knode_bench.config import CONF_DIR
from knode_bench.config.schema import register_configs
from knode_bench.evaluation.closed_loop import fly
from knode_bench.evaluation.metrics import tracking_metrics

SCHEMES = [
    ("rti (Riccati, compiled)", ["mpc=rti"]),
    ("rti (qrqp QP, compiled)", ["mpc=rti", "mpc.solver.riccati=false"]),
    ("rti (Riccati, CasADi VM)", ["mpc=rti", "mpc.solver.jit=false"]),
    ("gauss-newton sqp x5", ["mpc=sqp"]),
    ("exact NLP (ipopt)", ["mpc=exact"]),
]

TORRENTE_GP_MPC_MS = 1.49  # Torrente et al. 2021, 10 nodes (issue text)


def bench_case(overrides: list[str], duration: float) -> dict:
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="closed_loop", overrides=overrides)
    vehicle = instantiate(cfg.vehicle)
    model = build(cfg, "model")
    mpc = instantiate(cfg.mpc, _convert_="all")(model=model, vehicle=vehicle)
    flight = fly(instantiate(cfg.plant, _convert_="all"), mpc,
                 instantiate(cfg.traj, _convert_="all"), duration)
    m = tracking_metrics(flight.t_dense, flight.x_dense[:, :3], flight.pos_ref_dense)
    ms = 1e3 * flight.solve_time
    return {"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)),
            "rt": flight.t_dense[-1] / flight.wall_time, "dtw": m["dtw_3d"], "rmse": m["rmse"],
            "failed": int((~flight.success).sum())}


LEARNED = [(m, [f"model={m}"]) for m in ("nominal", "knode", "knode_xu", "knode_paper", "gp")]
# the same KNODE-MPC with its MLP left to CasADi's expanded scalar code (no C kernel)
LEARNED.insert(2, ("knode (CasADi MLP)", ["model=knode", "mpc.solver.compiled_residual=false"]))


def bench_learned(duration: float) -> None:
    """Solve time of MPC with each model (default RTI scheme) and the ratio to nominal's.

    The cases run interleaved (one flight each, in turn, ``repeats`` times; reported: the
    median over the flights of each flight's median), so a slow spell of this shared machine
    hits every model alike.
    """
    repeats = 3
    runs = {label: [] for label, _ in LEARNED}
    for _ in range(repeats):
        for label, overrides in LEARNED:
            runs[label].append(bench_case(overrides, duration))
    rows = {label: {**r[0], "median": float(np.median([x["median"] for x in r])),
                    "p99": float(np.median([x["p99"] for x in r]))} for label, r in runs.items()}
    nom = rows["nominal"]["median"]
    print(f"\n{'model in the MPC':18s} {'median ms':>9s} {'p99 ms':>8s} {'x nominal':>9s} "
          f"{'DTW 3-D':>8s} {'DTW/nominal':>11s} {'failed':>6s}")
    for m, r in rows.items():
        print(f"{m:18s} {r['median']:9.3f} {r['p99']:8.3f} {r['median'] / nom:9.2f} "
              f"{r['dtw']:8.4f} {r['dtw'] / rows['nominal']['dtw']:11.3f} {r['failed']:6d}")
    k, g = rows["knode"]["median"], rows["gp"]["median"]
    print("targets")
    print(f"  KNODE-MPC median <= 2 ms and <= 1.5x nominal: {k:.3f} ms, {k / nom:.2f}x "
          f"({'PASS' if k <= 2.0 and k / nom <= 1.5 else 'FAIL'})")
    print(f"  GP-MPC median <= 3x nominal: {g:.3f} ms, {g / nom:.2f}x "
          f"({'PASS' if g / nom <= 3.0 else 'FAIL'})")


# the same plant (our drag plant with first-order rotors of 30 ms, the MPC's motor model
# matched), flown by the 12-state MPC and by the motor-aware one; and RotorPy as shipped
MOTOR_CASE = ["plant.motor_tau=0.03", "vehicle.motor_tau=0.03"]
MOTOR = [("12-state", MOTOR_CASE), ("motor-aware", MOTOR_CASE + ["mpc/motor=first_order"]),
         ("motor-aware, RotorPy as shipped", ["plant=rotorpy", "mpc/motor=first_order"])]


def bench_motor(duration: float, repeats: int = 3) -> None:
    """Median RTI solve of the motor-aware MPC (16 states, commanded rotor speeds; no delay,
    nominal model) against the 12-state one on the same plant, interleaved as bench_learned."""
    runs = {label: [] for label, _ in MOTOR}
    for _ in range(repeats):
        for label, overrides in MOTOR:
            runs[label].append(bench_case(overrides, duration))
    print(f"\nmotor-aware MPC (first-order rotors, tau = 30 ms: 2 RK4 sub-steps per 50 ms step)"
          f"\n{'MPC':34s} {'median ms':>9s} {'p99 ms':>8s} {'x 12-state':>10s} {'RMSE m':>8s} "
          f"{'failed':>6s}")
    med = {k: float(np.median([r["median"] for r in v])) for k, v in runs.items()}
    for label, r in runs.items():
        print(f"{label:34s} {med[label]:9.3f} {np.median([x['p99'] for x in r]):8.3f} "
              f"{med[label] / med['12-state']:10.2f} {r[0]['rmse']:8.4f} {r[0]['failed']:6d}")
    ratio = med["motor-aware"] / med["12-state"]
    print("targets")
    print(f"  motor-aware median solve <= 2x the 12-state one: {ratio:.2f}x "
          f"({'PASS' if ratio <= 2.0 else 'FAIL'})")


def bench_online(duration: float, repeats: int = 3) -> None:
    """Online KNODE-MPC (#16) against the offline KNODE-MPC it starts from, both on the
    payload event with the same runtime-weight kernel: the MPC's solve time (median over
    the flights of each flight's median, interleaved) and one update's compute (the time
    the learner needs before its weights can fly, against the configured delay)."""
    from knode_bench.plants.events import EventPlant

    def one(model: str) -> tuple[float, list[float], float]:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="closed_loop",
                          overrides=[f"model={model}", "event=payload"])
        vehicle, learned = instantiate(cfg.vehicle), build(cfg, "model")
        mpc = instantiate(cfg.mpc, _convert_="all")(model=learned, vehicle=vehicle)
        plant = EventPlant(instantiate(cfg.plant, _convert_="all"), build(cfg, "event"))
        make = getattr(learned, "adapter", None)
        adapter = make(plant.sample_dt) if make is not None else None
        flight = fly(plant, mpc, instantiate(cfg.traj, _convert_="all"), duration,
                     adapter=adapter)
        updates = [1e3 * r["compute_s"] for r in adapter.log] if adapter is not None else []
        delay = float(cfg.model.online.delay) if adapter is not None else float("nan")
        return float(np.median(1e3 * flight.solve_time)), updates, delay

    runs: dict[str, list] = {"knode": [], "knode_online": []}
    for _ in range(repeats):
        for model in runs:
            runs[model].append(one(model))
    off = float(np.median([r[0] for r in runs["knode"]]))
    on = float(np.median([r[0] for r in runs["knode_online"]]))
    updates = np.concatenate([r[1] for r in runs["knode_online"]])
    delay = runs["knode_online"][0][2]
    print(f"\nonline KNODE-MPC (event=payload, {duration:.0f} s, {repeats} flights each)")
    print(f"  solve median: offline {off:.3f} ms, online {on:.3f} ms ({on / off:.2f}x)")
    print(f"  update: median {np.median(updates):.0f} ms, p99 {np.percentile(updates, 99):.0f} ms "
          f"of compute, {len(updates) // repeats} per flight; weights fly {1e3 * delay:.0f} ms "
          "after an update starts")
    print("targets")
    print(f"  online KNODE-MPC median solve <= 1.5x the offline one's: {on / off:.2f}x "
          f"({'PASS' if on / off <= 1.5 else 'FAIL'})")
    print(f"  an update's compute (p99) within its delay: "
          f"{np.percentile(updates, 99):.0f} ms <= {1e3 * delay:.0f} ms "
          f"({'PASS' if np.percentile(updates, 99) <= 1e3 * delay else 'FAIL'})")


def bench_training(model: str, factor: int, seeds: tuple[int, ...] = (0, 1, 2)) -> None:
    """KNODE training time on a model's full dataset, its seeds trained together as one
    ensemble (as train_models trains them), and seed 0's validation loss against a run
    ``factor`` times longer (same everything else)."""
    import dataclasses

    from knode_bench.training.data import load_or_generate
    from knode_bench.training.knode import train_knode, train_knode_ensemble

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="train", overrides=[f"model={model}"])
    ds = load_or_generate(cfg.model.data)
    vehicle, arch = instantiate(cfg.vehicle), cfg.model.architecture
    base = instantiate(cfg.model.training)
    args = (ds, vehicle, list(arch.inputs), list(arch.outputs), list(arch.hidden),
            arch.activation)
    start = time.perf_counter()
    together = train_knode_ensemble(*args, base, seeds=list(seeds))
    wall = time.perf_counter() - start
    n = len(ds.frame[ds.frame.split == "train"])
    label = f"seeds {seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else f"seed {seeds[0]}"
    limit = 10.0 * len(seeds)  # s: 10 s per seed-model
    print(f"  {model}, {label} trained together: {wall:.1f} s ({base.epochs} epochs on {n} "
          f"samples, {wall / len(seeds):.1f} s per seed-model; <= {limit:.0f} s: "
          f"{'PASS' if wall <= limit else 'FAIL'}; paper Table I: 1890 s for one)")
    long_cfg = dataclasses.replace(base, epochs=base.epochs * factor,
                                   val_every=base.val_every * factor)
    long_ = train_knode(*args, long_cfg, seed=seeds[0])
    ratio = together[0].best_val / long_.best_val
    print(f"  validation loss within 5 % of a {factor}x longer run (seed {seeds[0]}): "
          f"{ratio:.3f}x ({'PASS' if ratio <= 1.05 else 'FAIL'}; best {together[0].best_val:.4e} "
          f"against {long_.best_val:.4e} in {long_.seconds:.0f} s)")


def bench_real_training(model: str = "knode_real", seeds: tuple[int, ...] = (0, 1, 2),
                        limit_per_seed: float = 60.0) -> None:
    """One line: a KNODE's training on the real flights (plant=nanodrone), its seeds trained
    together as the real_flights study trains them; skipped, in one line, without the data."""
    import os
    from pathlib import Path

    from knode_bench.training.build import base_model
    from knode_bench.training.data import load_or_generate
    from knode_bench.training.knode import train_knode_ensemble

    root = Path(os.environ.get("KNODE_BENCH_REAL_DATA") or "data/nanodrone-sysid")
    if not (root / "raw" / "SHA256SUMS").exists():
        print(f"  {model} on the real flights: skipped (no data at {root}; set "
              "KNODE_BENCH_REAL_DATA or run make real-data)")
        return
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="train", overrides=[f"model={model}", "plant=nanodrone",
                                                      f"plant.root={root}"])
    ds = load_or_generate(cfg.model.data)
    arch, m = cfg.model.architecture, cfg.model
    loss = instantiate(m.loss) if m.get("loss") else None
    start = time.perf_counter()
    train_knode_ensemble(ds, instantiate(cfg.vehicle), list(arch.inputs), list(arch.outputs),
                         list(arch.hidden), arch.activation, instantiate(m.training),
                         list(seeds), model, base=base_model(m), loss=loss)
    per = (time.perf_counter() - start) / len(seeds)
    print(f"  {model} on the real flights, seeds {seeds[0]}-{seeds[-1]} trained together: "
          f"{per * len(seeds):.1f} s, {per:.1f} s per seed (<= {limit_per_seed:.0f} s per "
          f"seed: {'PASS' if per <= limit_per_seed else 'FAIL'})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=20.0, help="flight length, s")
    parser.add_argument("--quick", action="store_true", help="skip the slow exact NLP")
    parser.add_argument("--skip-training", action="store_true",
                        help="skip the training benchmark (its 10x runs take minutes)")
    parser.add_argument("--train-models", nargs="+", default=["knode_paper"],
                        help="models whose training is benchmarked")
    parser.add_argument("--only-training", action="store_true", help="only the training part")
    parser.add_argument("--only-online", action="store_true", help="only the online-KNODE part")
    parser.add_argument("--only-l4casadi", action="store_true",
                        help="only the l4casadi comparison")
    parser.add_argument("--only-motor", action="store_true", help="only the motor-aware MPC")
    args = parser.parse_args()
    register_configs()
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"case: nominal MPC, N=20, dt=0.05 s, 4 m circle at 1 m/s, drag plant, {args.duration:.0f} s\n")
    rows = {}
    if args.only_online:
        bench_online(args.duration)
        return
    if args.only_motor:
        bench_motor(args.duration)
        return
    if args.only_l4casadi:
        from benchmarks.l4casadi_bench import bench_l4casadi

        bench_l4casadi(args.duration)
        return
    if args.only_training:
        for model in args.train_models:
            print(f"\nKNODE training (model={model}, its full dataset)")
            bench_training(model, 10)
        print("\nKNODE training on the real flights")
        bench_real_training()
        return
    for name, overrides in SCHEMES:
        if args.quick and "exact" in name:
            continue
        rows[name] = bench_case(overrides, args.duration)
    ref = rows.get("exact NLP (ipopt)")
    print(f"{'scheme':28s} {'median ms':>9s} {'p99 ms':>8s} {'x real time':>11s} "
          f"{'DTW 3-D':>8s} {'RMSE m':>8s} {'RMSE vs exact':>13s} {'failed':>6s}")
    for name, r in rows.items():
        rel = f"{100 * (r['rmse'] / ref['rmse'] - 1):+.2f} %" if ref else "n/a"
        print(f"{name:28s} {r['median']:9.3f} {r['p99']:8.3f} {r['rt']:11.1f} "
              f"{r['dtw']:8.4f} {r['rmse']:8.4f} {rel:>13s} {r['failed']:6d}")
    fast = rows["rti (Riccati, compiled)"]
    print("\ntargets")
    print(f"  nominal MPC median solve <= 1 ms: {fast['median']:.3f} ms "
          f"({'PASS' if fast['median'] <= 1.0 else 'FAIL'}); "
          f"{TORRENTE_GP_MPC_MS / fast['median']:.1f}x faster than the 1.49 ms reference")
    print(f"  20 s flight >= 10x real time: {fast['rt']:.1f}x "
          f"({'PASS' if fast['rt'] >= 10 else 'FAIL'})")
    if ref:
        print(f"  exact NLP / RTI solve-time ratio: {ref['median'] / fast['median']:.0f}x; "
              f"tracking given up by RTI: {100 * (fast['rmse'] / ref['rmse'] - 1):+.2f} % RMSE, "
              f"{100 * (fast['dtw'] / ref['dtw'] - 1):+.2f} % DTW")
    bench_learned(args.duration)
    bench_motor(args.duration)
    print("\nour MLP C kernel against l4casadi, the same KNODE-MPC solve")
    from benchmarks.l4casadi_bench import bench_l4casadi

    bench_l4casadi(args.duration)
    bench_online(args.duration)
    if not args.skip_training:
        for model in args.train_models:
            print(f"\nKNODE training (model={model}, its full dataset)")
            bench_training(model, 10)
        print("\nKNODE training on the real flights")
        bench_real_training()


if __name__ == "__main__":
    main()
