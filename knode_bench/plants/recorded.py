"""Recorded flight logs as the plant (``plant=recorded``): train and evaluate on real logs.

Each entry of ``flights`` names a parquet log (schema in ``records/flight_log.py``) and its split:
``train`` and ``val`` logs make the training dataset (tasks.generate_data / tasks.train
with a cascade model), ``test`` logs are predicted open loop (tasks.cascade_open_loop).
A log cannot be flown in closed loop: the closed-loop task refuses this plant.
"""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar, Optional, Sequence

import pandas as pd

from knode_bench.config.checks import Rule, declare, enforce, field_value
from knode_bench.records.flight_log import FlightLogError, read_log

SPLITS = ("train", "val", "test")


@declare(flights=Rule(lambda v: isinstance(v, (list, tuple)) and len(v) > 0,
                      "a list of {path, split} flight logs (split: train, val or test)"))
class RecordedPlant:
    """Flight logs standing in for a simulated plant.

    Args:
        flights: entries {path, split, radius (m, optional), speed (m/s, optional)}.
        name: recorded in every result row.
    """

    interface: ClassVar[str] = "logs"

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """Every listed log exists, has a known split and follows the flight-log schema."""
        flights = field_value(node, "flights")
        if not flights:
            return (f"flights={flights} is invalid; allowed: a list of {{path, split}} flight "
                    f"logs with split one of {', '.join(SPLITS)}")
        for i, f in enumerate(flights):
            split, path = f.get("split"), Path(str(f.get("path")))
            if split not in SPLITS:
                return f"flights[{i}].split={split} is invalid; allowed: {', '.join(SPLITS)}"
            if not path.exists():
                return (f"flights[{i}].path={path} is invalid; allowed: an existing flight "
                        "log (parquet, schema in knode_bench/records/flight_log.py)")
            try:
                read_log(path)
            except (FlightLogError, OSError, ValueError) as exc:
                first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                return f"flights[{i}].path={path} is invalid; allowed: a flight log ({first})"
        return None

    def __init__(self, flights: Sequence[dict], name: str = "recorded") -> None:
        self.flights = flights
        enforce(self, "plant")
        self.flights = [{"path": Path(str(f.get("path"))), "split": f.get("split"),
                         "radius": float(f.get("radius") or 0.0),
                         "speed": float(f.get("speed") or 0.0)} for f in flights]
        self.name = name

    def _read(self, splits: Sequence[str]) -> list[tuple[str, dict, pd.DataFrame]]:
        out = []
        for i, f in enumerate(self.flights):
            if f["split"] in splits:
                meta = {"traj_id": f"{f['split']}{i}_{f['path'].stem}", "radius": f["radius"],
                        "speed": f["speed"], "path": str(f["path"])}
                out.append((f["split"], meta, read_log(f["path"])))
        return out

    def logs(self) -> list[tuple[str, dict, pd.DataFrame]]:
        """The train and val logs (validated), for the training dataset."""
        return self._read(("train", "val"))

    def test_logs(self) -> list[tuple[str, dict, pd.DataFrame]]:
        """The test logs (or, without any, the val logs) for open-loop prediction."""
        return self._read(("test",)) or self._read(("val",))

    def describe(self) -> dict:
        return {"flights": [{**f, "path": str(f["path"])} for f in self.flights]}
