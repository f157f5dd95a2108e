"""The nano-drone benchmark's real flights as a plant (``plant=nanodrone``): logs only.

Reads the raw flights from ``root`` (``KNODE_BENCH_REAL_DATA``), imports them
(:mod:`knode_bench.plants.nanodrone`: checksums, spikes, rad/s, imu_lag, airborne crop)
into the cache, keyed by the content of the raw files and the importer's settings, and
offers them split into train / val / test flights. Nothing is flown: the closed-loop task
refuses this plant (its interface is ``rotor_logs``).

Splits name flights by stem (``melon_20251017_run1``) or prefix (``melon``, ``random1``).
The default is the published one: train on square, random1, random2 and multisine (the
published "chirp"), test on melon; validation is the last run of each training family.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import ClassVar, Optional, Sequence

import pandas as pd

from knode_bench.config.checks import declare, enforce, field_value
from knode_bench.plants import nanodrone as nd
from knode_bench.records.cache import cache_root, spec_hash
from knode_bench.records.flight_log import read_log, write_log
from knode_bench.records.locks import exclusive

TRAIN = ("square", "random1", "random2", "multisine")
TEST = ("melon",)
IMPORTER = {"erpm_jump": nd.ERPM_JUMP, "erpm_max": nd.ERPM_MAX, "pole_pairs": nd.POLE_PAIRS,
            "max_lag": nd.MAX_LAG, "weak_peak": nd.WEAK_PEAK, "margin_m": nd.GROUND_MARGIN,
            "transient_s": nd.TRANSIENT, "version": 2}


def stems_of(root: Path) -> list[str]:
    """The flights SHA256SUMS lists under root/raw (stems)."""
    return sorted(Path(n).stem for n in nd.read_checksums(Path(root) / "raw")
                  if n.endswith(".parquet"))


def expand(entries: Sequence[str], stems: Sequence[str], key: str) -> list[str]:
    """The stems each entry names (itself, or every stem it prefixes); raises ValueError
    with one line for an entry that names none."""
    out = []
    for e in entries:
        hit = [s for s in stems if s == e or s.startswith(f"{e}_")]
        if not hit:
            families = sorted({s.split("_")[0] for s in stems})
            raise ValueError(f"{key}={e} is invalid; allowed: a flight stem or family of "
                             f"{', '.join(families)}")
        out += [s for s in hit if s not in out]
    return out


def resolve_splits(stems: Sequence[str], train: Sequence[str], val: Optional[Sequence[str]],
                   test: Sequence[str]) -> dict[str, list[str]]:
    """{split: stems}. ``val`` None: the last run of each training family, taken out of
    train. Raises ValueError (one line) for an unknown name or a flight in two splits."""
    tr = expand(train, stems, "train")
    te = expand(test, stems, "test")
    if val is None:
        last = {}
        for s in tr:
            last[s.split("_")[0]] = s  # stems sorted: the family's last run wins
        va = sorted(last.values())
        tr = [s for s in tr if s not in va]
    else:
        va = expand(val, stems, "val")
    splits = {"train": tr, "val": va, "test": te}
    seen: dict[str, str] = {}
    for name, members in splits.items():
        for s in members:
            if s in seen:
                raise ValueError(f"{name}={s} is invalid; allowed: a flight in one split "
                                 f"only (it is in {seen[s]} too)")
            seen[s] = name
    return splits


def _import_dir(root: Path) -> tuple[str, Path]:
    """(key, cache directory) of the import of ``root``'s raw files: keyed by their
    checksums and the importer's settings."""
    sums = nd.read_checksums(Path(root) / "raw")
    key = spec_hash({"sha256": sorted(sums.items()), "importer": IMPORTER})
    return key, cache_root() / "flights" / "nanodrone" / key


def imported(root: Path, stems: Sequence[str]) -> dict[str, pd.DataFrame]:
    """The v2 logs of ``stems``, imported once into the cache (:func:`_import_dir`)."""
    key, out_dir = _import_dir(root)
    with exclusive(out_dir.with_suffix(".lock")):
        if not (out_dir / "import.json").exists():
            flights = nd.import_all(root)
            for f in flights:
                write_log(f.log, out_dir / f"{f.stem}.parquet", meta=f.meta)
            summary = {"key": key, "importer": IMPORTER,
                       "flights": {f.stem: f.meta for f in flights}}
            (out_dir / "import.json").write_text(json.dumps(summary, indent=1))
    return {s: read_log(out_dir / f"{s}.parquet") for s in stems}


def import_summary(root: Path) -> dict:
    """The cached import's summary (per flight: counts, lag, crop), importing if needed."""
    imported(root, [])
    return json.loads((_import_dir(root)[1] / "import.json").read_text())


def summary_table(summary: dict) -> pd.DataFrame:
    """One row per imported flight: rows, crop, lag (found, used, peak, weak), spikes,
    missing samples and repeated rows per group of signals (counts and % of raw rows)."""
    rows = []
    for stem, m in summary["flights"].items():
        row = {"flight": stem, "rows_raw": m["rows_raw"], "rows": m["rows"],
               "imu_lag_found": m["imu_lag_found"], "imu_lag": m["imu_lag"],
               "imu_lag_peak": m["imu_lag_peak"], "imu_lag_weak": m.get("imu_lag_weak", False),
               **m["steps"]["remove_spikes"]}
        for group, n in m["repeats"].items():
            row[f"repeats_{group}"] = n
            row[f"repeats_{group}_pct"] = 100.0 * n / m["rows_raw"]
        rows.append(row)
    return pd.DataFrame(rows)


class NanodroneSource:
    """The import task's source (``source=nanodrone``): the raw flights under ``root``."""

    def __init__(self, root: str, name: str = "nanodrone") -> None:
        self.root, self.name = Path(str(root)), name
        problem = _root_problem(self.root)
        if problem:
            raise ValueError(f"source.{problem}")

    def run(self) -> tuple[pd.DataFrame, list]:
        """(per-flight summary table, cross-check rows against the processed files)."""
        summary = import_summary(self.root)
        lags = {stem: m["imu_lag"] for stem, m in summary["flights"].items()}
        return summary_table(summary), nd.cross_check(self.root, lags)

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        return _root_problem(field_value(node, "root"))


def _root_problem(root) -> Optional[str]:
    path = Path(str(root))
    if not (path / "raw" / "SHA256SUMS").exists():
        return (f"root={path} is invalid; allowed: the nano-drone dataset's directory "
                f"(with raw/SHA256SUMS); {nd.HOW_TO_GET}")
    try:
        nd.verify(path / "raw")
    except nd.DataError as exc:
        return f"root={path} is invalid; allowed: unaltered data ({exc})"
    return None


@declare()
class NanodronePlant:
    """Real Crazyflie flights (logs interface).

    Args:
        root: the dataset's directory (raw/ with SHA256SUMS).
        train, test: flights by stem or family prefix; val: likewise, or None for the last
            run of each training family.
        name: recorded in every result row.
    """

    interface: ClassVar[str] = "rotor_logs"

    @staticmethod
    def __config_cross__(node) -> Optional[str]:
        """The data is there and unaltered, the names are known, the splits disjoint."""
        root = field_value(node, "root")
        problem = _root_problem(root)
        if problem:
            return problem
        try:
            resolve_splits(stems_of(Path(str(root))), list(field_value(node, "train") or []),
                           field_value(node, "val"), list(field_value(node, "test") or []))
        except ValueError as exc:
            return str(exc)
        return None

    def __init__(self, root: str, train: Sequence[str] = TRAIN,
                 val: Optional[Sequence[str]] = None, test: Sequence[str] = TEST,
                 name: str = "nanodrone") -> None:
        self.root, self.name = Path(str(root)), name
        self.train, self.val, self.test = list(train), None if val is None else list(val), \
            list(test)
        enforce(self, "plant")
        self.splits = resolve_splits(stems_of(self.root), self.train, self.val, self.test)

    def flights(self, split: str) -> dict[str, pd.DataFrame]:
        """{stem: v2 log} of one split (train, val or test)."""
        return imported(self.root, self.splits[split])

    def _logs(self, splits: Sequence[str]) -> list[tuple[str, dict, pd.DataFrame]]:
        return [(split, {"traj_id": stem, "path": str(self.root / "raw" / f"{stem}.parquet")},
                 log) for split in splits for stem, log in self.flights(split).items()]

    def logs(self) -> list[tuple[str, dict, pd.DataFrame]]:
        """The train and val logs, as FlightLogPlant offers them."""
        return self._logs(("train", "val"))

    def test_logs(self) -> list[tuple[str, dict, pd.DataFrame]]:
        return self._logs(("test",))

    def data_facts(self, vehicle=None) -> list[dict]:
        """Per flight of every split: aggregates of its import (lag, its correlation peak,
        spikes, missing samples, whole-row repeats in % of the raw rows, airborne rows) and,
        given the vehicle, the fits of plants.nanodrone_fits (thrust coefficient, torque
        R^2, the motors' lag; computed once per import and vehicle, cached)."""
        summary = import_summary(self.root)
        flights = summary["flights"]
        fits = self._fits(vehicle, summary["key"]) if vehicle is not None else {}
        rows = []
        for split, stems in self.splits.items():
            for stem in stems:
                m = flights[stem]
                facts = {"imu_lag": m["imu_lag"], "imu_lag_found": m["imu_lag_found"],
                         "imu_lag_peak": m["imu_lag_peak"],
                         "imu_lag_weak": float(m.get("imu_lag_weak", False)),
                         "spikes": m["steps"]["remove_spikes"]["spikes"],
                         "missing": m["steps"]["remove_spikes"]["missing"],
                         "rows": m["rows"],
                         **{f"repeats_{g}_pct": 100.0 * n / m["rows_raw"]
                            for g, n in m["repeats"].items()}}
                facts.update(fits.get(stem, {}))
                rows += [{"traj": stem, "split": split, "metric": f"data_{k}",
                          "value": float(v)} for k, v in facts.items()]
        return rows

    def _fits(self, vehicle, import_key: str) -> dict[str, dict[str, float]]:
        from dataclasses import asdict

        import numpy as np

        from knode_bench.plants.nanodrone_fits import flight_fits
        from knode_bench.records.cache import cached_arrays

        stems = [s for members in self.splits.values() for s in members]
        spec = {"import": import_key, "vehicle": asdict(vehicle),
                "stems": stems, "fits": 3}

        def make() -> dict:
            logs = imported(self.root, stems)
            table = [flight_fits(logs[s], logs[s]["imu_az"].to_numpy(float), vehicle)
                     for s in stems]
            names = sorted(table[0])
            return {"names": np.array(names),
                    "values": np.array([[t[n] for n in names] for t in table])}

        arrays = cached_arrays("nanodrone_fits", spec, make)
        names = [str(n) for n in arrays["names"]]
        return {s: dict(zip(names, map(float, row))) for s, row in zip(stems, arrays["values"])}

    def describe(self) -> dict:
        return {"root": str(self.root), "splits": self.splits}
