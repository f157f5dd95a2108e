"""Recorded flight logs as the plant (``plant=recorded``): train and evaluate on real logs.

Each entry of ``flights`` names a parquet log (schema in ``logs.py``) and its split:
``train`` and ``val`` logs make the training dataset (tasks.generate_data / tasks.train
with a cascade model), ``test`` logs are predicted open loop (tasks.cascade_open_loop).
A log cannot be flown in closed loop: the closed-loop task refuses this plant.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

import pandas as pd

from knode_bench.cascade.logs import read_log

SPLITS = ("train", "val", "test")


class RecordedPlant:
    """Flight logs standing in for a simulated plant.

    Args:
        flights: entries {path, split, radius (m, optional), speed (m/s, optional)}.
        name: recorded in every result row.
    """

    def __init__(self, flights: Sequence[dict], name: str = "recorded") -> None:
        if not flights:
            raise ValueError("plant.flights is empty; allowed: a list of {path, split} "
                             f"with split one of {', '.join(SPLITS)}")
        self.flights = []
        for i, f in enumerate(flights):
            split = f.get("split")
            if split not in SPLITS:
                raise ValueError(f"plant.flights[{i}].split={split!r} is invalid; allowed: "
                                 f"{', '.join(SPLITS)}")
            path = Path(str(f.get("path")))
            if not path.exists():
                raise ValueError(f"plant.flights[{i}].path={path} does not exist; allowed: a "
                                 "flight log (parquet, schema in knode_bench/cascade/logs.py)")
            self.flights.append({"path": path, "split": split,
                                 "radius": float(f.get("radius") or 0.0),
                                 "speed": float(f.get("speed") or 0.0)})
        self.name = name

    def _read(self, splits: Sequence[str]) -> list[tuple[str, dict, pd.DataFrame]]:
        out = []
        for i, f in enumerate(self.flights):
            if f["split"] in splits:
                meta = {"traj_id": f"{f['split']}{i}_{f['path'].stem}", "radius": f["radius"],
                        "speed": f["speed"], "path": str(f["path"])}
                out.append((f["split"], meta, read_log(f["path"])))
        return out

    def logs(self, spec=None) -> list[tuple[str, dict, pd.DataFrame]]:
        """The train and val logs (validated), for the training dataset."""
        return self._read(("train", "val"))

    def test_logs(self, cfg=None) -> list[tuple[str, dict, pd.DataFrame]]:
        """The test logs (or, without any, the val logs) for open-loop prediction."""
        return self._read(("test",)) or self._read(("val",))

    def describe(self) -> dict:
        return {"flights": [{**f, "path": str(f["path"])} for f in self.flights]}
