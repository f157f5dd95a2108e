"""Learned-dynamics acceptance: medians over seeds of DTW normalised by nominal's.

    python -m benchmarks.acceptance [--seeds 0 1 2]

Cases (defaults of every config otherwise):
  open loop  : 4 m validation circle at 1 m/s, the 8 s validation flight, 1 s windows;
  closed loop: 4 m circle at 1 m/s (20 s);
  closed loop: lemniscate of radius 5 m at 1.25 m/s (20 s), a shape and speed absent from
               the training data.
Models: knode (best variant, envelope data), knode_extended (its network on planar
circles), knode_xu and knode_paper (the paper's [x, u] input and flights), gp. Writes every run under outputs/acceptance/<time>/ and a summary parquet.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from hydra import compose, initialize_config_dir

from knode_bench.config import CONF_DIR
from knode_bench.config.schema import register_configs
from knode_bench.experiments.closed_loop import run_closed_loop
from knode_bench.experiments.open_loop import run_open_loop
from knode_bench.records.tables import write_parquet

MODELS = ["knode", "knode_extended", "knode_xu", "knode_paper", "gp"]
CASES = {
    "open_loop_val_circle": ("open_loop", ["traj=circle", "radius=4", "speed=1.0", "duration=8"]),
    "closed_loop_circle": ("closed_loop", ["traj=circle", "radius=4", "speed=1.0"]),
    "closed_loop_lemniscate": ("closed_loop", ["traj=lemniscate", "radius=5", "speed=1.25"]),
}
BOUNDS = {  # (case, model) -> bound on the median DTW ratio vs nominal
    ("open_loop_val_circle", "knode"): 0.2, ("open_loop_val_circle", "gp"): 0.2,
    ("closed_loop_circle", "knode"): 0.5, ("closed_loop_lemniscate", "knode"): 0.5,
}


def compose_task(task: str, overrides: list[str]):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name=task, overrides=overrides)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--models", nargs="+", default=MODELS)
    args = parser.parse_args()
    register_configs()
    root = Path("outputs") / "acceptance" / time.strftime("%Y-%m-%d_%H-%M-%S")
    rows = []
    nominal_cl: dict[str, float] = {}
    for case, (task, over) in CASES.items():
        if task == "closed_loop":
            out = root / case / "nominal"
            cfg = compose_task(task, over + ["model=nominal", f"output_dir={out}", "progress=false"])
            nominal_cl[case] = run_closed_loop(cfg)["metrics"]["dtw_3d"]
        for model in args.models:
            for seed in args.seeds:
                out = root / case / f"{model}_seed{seed}"
                cfg = compose_task(task, over + [f"model={model}", f"seed={seed}",
                                                 f"output_dir={out}", "progress=false"])
                if task == "open_loop":
                    ratio = run_open_loop(cfg)["metrics"][model]["dtw_3d_vs_nominal"]
                else:
                    ratio = run_closed_loop(cfg)["metrics"]["dtw_3d"] / nominal_cl[case]
                rows.append({"case": case, "model": model, "seed": seed, "dtw_vs_nominal": ratio})
    df = pd.DataFrame(rows)
    write_parquet(df, root / "summary.parquet")
    print(f"\nDTW / nominal's DTW, median over seeds {args.seeds} [IQR]   ({root})")
    print(f"{'case':26s} " + " ".join(f"{m:>22s}" for m in args.models))
    for case in CASES:
        cells = []
        for m in args.models:
            v = df[(df.case == case) & (df.model == m)].dtw_vs_nominal.to_numpy()
            q1, med, q3 = np.percentile(v, [25, 50, 75])
            bound = BOUNDS.get((case, m))
            mark = "" if bound is None else (" ok" if med <= bound else " MISS")
            cells.append(f"{med:.3f} [{q1:.3f}-{q3:.3f}]{mark}")
        print(f"{case:26s} " + " ".join(f"{c:>22s}" for c in cells))
    print("bounds: " + ", ".join(f"{m} {c} <= {b}" for (c, m), b in BOUNDS.items()))


if __name__ == "__main__":
    main()
