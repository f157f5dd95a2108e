"""Source adapter for the nano-drone system-identification flights (Busetto et al. 2026).

Reads the raw Crazyflie 2.1 Brushless logs (100 Hz; columns and upstream processing in the
dataset's README) from a directory the user gives (``KNODE_BENCH_REAL_DATA``), checks them
against ``raw/SHA256SUMS``, and turns each into a flight log v2
(:mod:`knode_bench.records.flight_log`). Each processing step is one named function, and
the rows it changed are counted in the log's metadata:

1. :func:`remove_spikes`: the upstream rule (a jump > 1e5 ERPM between steps, or
   |ERPM| > 3e5: missing, with both neighbours, then back/forward filled), and the missing
   samples filled the same way;
2. :func:`erpm_to_rad_s`: Omega = ERPM 2 pi / (6 * 60) (6 pole pairs, as upstream);
3. :func:`imu_lag`: the shift between sum Omega^2 and the IMU thrust proxy m a_z that
   maximises their correlation (the motor columns are shifted by it);
4. :func:`airborne`: the flight without take-off and landing (the logs' ``is_flying`` flag
   is set on every row, so the height decides).

The upstream's last step (alignment to their simulated references, offset removal) cannot
be reproduced: the references are not published with the raw files.

The files have no licence: nothing here copies them into the project. Derived logs go to
the cache only (experiments.import_flights).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np
import pandas as pd

from knode_bench.physics.layout import Q_QUAT as QUAT
from knode_bench.records import flight_log as fl

ERPM_JUMP = 1e5  # ERPM per sample: a larger step is a spike (upstream rule)
ERPM_MAX = 3e5  # ERPM: a larger magnitude is a spike (upstream rule)
POLE_PAIRS = 6  # 1: the motors' pole pairs (upstream assumption)
SAMPLE_DT = 0.01  # s: the logs' sample time (100 Hz)
MAX_LAG = 10  # samples: the largest imu_lag searched, either sign
WEAK_PEAK = 0.3  # 1: a correlation peak below it gives the other flights' median lag
GROUND_MARGIN = 0.10  # m above the take-off height from which the vehicle is airborne
TRANSIENT = 1.0  # s cut after take-off and before landing
HOW_TO_GET = ("set KNODE_BENCH_REAL_DATA to the dataset's directory (../shared/datasets/"
              "nanodrone-sysid here) or run `make real-data`")

MOTORS = ("m1", "m2", "m3", "m4")
# raw column -> flight-log v2 column
# (the IMU's body-z specific force az [m/s^2] is kept as imu_az: the thrust fit reads it)
RENAME: Mapping[str, str] = {
    "wx": "p", "wy": "q", "wz": "r", "Vbat": "vbat",
    **{f"{m}_thrust": f"motor_cmd{i + 1}" for i, m in enumerate(MOTORS)}}
STATE = ("x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz")
ERPM = tuple(f"{m}_erpm" for m in MOTORS)
COMMANDS = tuple(f"{m}_thrust" for m in MOTORS)
# the groups of signals whose repeated rows are counted (rows resampled from asynchronous
# messages repeat the last value of a group that had no new message)
GROUPS: Mapping[str, tuple[str, ...]] = {"state": STATE, "motors": ERPM, "commands": COMMANDS}


class DataError(ValueError):
    """A missing, altered or unreadable data file; the message is one line naming it."""


def read_checksums(root: Path) -> dict[str, str]:
    """{file name: sha256} of ``root/SHA256SUMS``."""
    sums = Path(root) / "SHA256SUMS"
    if not sums.exists():
        raise DataError(f"{sums} is missing; {HOW_TO_GET}")
    out = {}
    for line in sums.read_text().splitlines():
        if line.strip():
            digest, name = line.split(maxsplit=1)
            out[name.strip().lstrip("*")] = digest
    return out


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def verify(root: Path, names: Optional[Sequence[str]] = None) -> dict[str, str]:
    """Check ``names`` (default: every file SHA256SUMS lists) against their checksums;
    returns {name: sha256}. Raises DataError (one line) for a missing or altered file."""
    sums = read_checksums(root)
    out = {}
    for name in (names if names is not None else sorted(sums)):
        path = Path(root) / name
        if name not in sums:
            raise DataError(f"{path} is not listed in {Path(root) / 'SHA256SUMS'}")
        if not path.exists():
            raise DataError(f"{path} is missing; {HOW_TO_GET}")
        digest = sha256(path)
        if digest != sums[name]:
            raise DataError(f"{path} is altered (sha256 {digest[:12]}..., expected "
                            f"{sums[name][:12]}...); {HOW_TO_GET}")
        out[name] = digest
    return out


def remove_spikes(erpm: np.ndarray) -> tuple[np.ndarray, int, int]:
    """Motor spikes removed by the upstream rule.

    Args:
        erpm: (N, 4) rotor speeds [ERPM], NaN where a sample is missing.
    Returns:
        (N, 4) ERPM with spikes (and their two neighbours) and missing samples back-filled,
        then forward-filled; the number of spike samples; the number of missing samples.
    """
    e = np.array(erpm, dtype=float)
    missing = ~np.isfinite(e)
    jump = np.zeros_like(missing)
    jump[1:] = np.abs(np.diff(e, axis=0)) > ERPM_JUMP  # NaN compares False
    spike = jump | (np.abs(np.nan_to_num(e)) > ERPM_MAX)
    bad = spike.copy()
    bad[1:] |= spike[:-1]
    bad[:-1] |= spike[1:]
    e[bad | missing] = np.nan
    filled = pd.DataFrame(e).bfill().ffill().to_numpy()
    return filled, int(spike.sum()), int(missing.sum())


def erpm_to_rad_s(erpm: np.ndarray) -> np.ndarray:
    """Rotor speed [rad/s] from electrical RPM: ERPM 2 pi / (POLE_PAIRS * 60 s)."""
    return np.asarray(erpm, dtype=float) * 2.0 * np.pi / (POLE_PAIRS * 60.0)


def imu_lag(omega: np.ndarray, accel_z: np.ndarray,
            max_lag: int = MAX_LAG) -> tuple[int, float]:
    """The shift (samples) by which the rotor speeds lead the IMU's thrust proxy.

    Args:
        omega: (N, 4) rotor speeds [rad/s]; accel_z: (N,) IMU specific force along the body
            z axis [m/s^2] (proportional to the thrust, m a_z).
    Returns:
        (lag, peak): the lag L in [-max_lag, max_lag] maximising the correlation of
        sum Omega^2 at i with a_z at i + L, and that correlation [1]. Shifting the rotor
        speeds L samples later (:func:`shift`) aligns them with the IMU.
    """
    s = np.sum(np.asarray(omega, float) ** 2, axis=1)
    a = np.asarray(accel_z, float)
    best = (0, -np.inf)
    n = len(s)
    for lag in range(-max_lag, max_lag + 1):
        x = s[max(0, -lag):n - max(0, lag)]
        y = a[max(0, lag):n - max(0, -lag)]
        if len(x) > 2 and np.std(x) > 0 and np.std(y) > 0:
            c = float(np.corrcoef(x, y)[0, 1])
            if c > best[1]:
                best = (lag, c)
    return best


def shift(values: np.ndarray, lag: int) -> np.ndarray:
    """(N, k) values delayed by ``lag`` samples (row i takes row i - lag), the ends held."""
    v = np.asarray(values)
    idx = np.clip(np.arange(len(v)) - int(lag), 0, len(v) - 1)
    return v[idx]


def airborne(z: np.ndarray, flying: np.ndarray, dt: float = SAMPLE_DT,
             margin: float = GROUND_MARGIN, transient: float = TRANSIENT) -> slice:
    """The airborne part: the longest run of samples with ``flying`` set and z above the
    ground (the lower of the take-off and landing heights, medians of the first and last
    0.2 s: a log may start in the air) plus ``margin`` [m], less ``transient`` [s] at
    either end. An empty slice where none is left."""
    z = np.asarray(z, float)
    edge = max(1, int(round(0.2 / dt)))
    ground = min(float(np.median(z[:edge])), float(np.median(z[-edge:])))
    up = (z > ground + margin) & (np.asarray(flying) > 0.5)
    best, start = (0, 0), None
    for i, u in enumerate(np.append(up, False)):
        if u and start is None:
            start = i
        elif not u and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    cut = int(round(transient / dt))
    lo, hi = best[0] + cut, best[1] - cut
    return slice(lo, hi) if hi > lo else slice(0, 0)


def fill_repeats(x: np.ndarray, repeated: np.ndarray) -> np.ndarray:
    """(N, 13) states with the rows marked ``repeated`` replaced by linear interpolation
    between the nearest fresh rows (ends held), the quaternion renormalised."""
    frame = pd.DataFrame(np.asarray(x, float))
    frame[np.asarray(repeated, bool)] = np.nan
    out = frame.interpolate(limit_direction="both").to_numpy().copy()
    q = out[:, QUAT]
    out[:, QUAT] = q / np.linalg.norm(q, axis=1, keepdims=True)
    return out


def repeats(frame: pd.DataFrame, groups: Mapping[str, Sequence[str]] = GROUPS) -> dict:
    """Rows equal to the previous row, per group of columns and for whole rows [count]."""
    out = {}
    for name, cols in {**groups, "row": tuple(c for g in groups.values() for c in g)}.items():
        v = frame[list(cols)].to_numpy(float)
        same = np.all((v[1:] == v[:-1]) | (np.isnan(v[1:]) & np.isnan(v[:-1])), axis=1)
        out[name] = int(same.sum())
    return out


@dataclass(frozen=True)
class ImportedFlight:
    """One imported flight: the v2 log and its metadata (steps, counts, lag)."""

    stem: str
    log: pd.DataFrame
    meta: dict


def import_flight(path: Path, digest: str, lag: Optional[int] = None) -> ImportedFlight:
    """One raw log as a flight log v2 (columns renamed; rotor speeds in rad/s, de-spiked
    and shifted by the flight's imu_lag, or by ``lag`` where given; cropped to the airborne
    part). The metadata holds each step's counts, the lag and its correlation peak."""
    path = Path(path)
    try:
        raw = pd.read_parquet(path)
    except Exception as exc:  # pyarrow errors for a corrupt file
        raise DataError(f"{path} is not a readable parquet file ({type(exc).__name__}); "
                        f"{HOW_TO_GET}") from exc
    need = [c for c in ("t", *STATE, *ERPM, *COMMANDS, "az", "Vbat", "is_flying")
            if c not in raw.columns]
    if need:
        raise DataError(f"{path} lacks column(s) {', '.join(need)}; {HOW_TO_GET}")
    counts = repeats(raw)
    erpm, spikes, missing = remove_spikes(raw[list(ERPM)].to_numpy(float))
    omega = erpm_to_rad_s(erpm)
    found, peak = imu_lag(omega, raw["az"].to_numpy(float))
    used = found if lag is None else int(lag)
    omega = shift(omega, used)
    crop = airborne(raw["z"].to_numpy(float), raw["is_flying"].to_numpy(float))
    keep = raw.iloc[crop]
    log = keep[["t", *STATE, *COMMANDS, "Vbat", "az"]].rename(
        columns={**RENAME, "az": "imu_az"}).reset_index(drop=True)
    log["t"] = log["t"] - float(log["t"].iloc[0]) if len(log) else log["t"]
    for i, col in enumerate(fl.ROTOR_SPEEDS):
        log[col] = omega[crop, i]
    log["raw_row"] = np.arange(len(raw))[crop]
    state_repeat = np.zeros(len(raw), bool)
    v = raw[list(STATE)].to_numpy(float)
    state_repeat[1:] = np.all(v[1:] == v[:-1], axis=1)
    log["state_repeat"] = state_repeat[crop]
    meta = {"source": path.name, "sha256": digest, "imu_lag": int(used),
            "imu_lag_found": int(found), "imu_lag_peak": float(peak),
            "rows_raw": int(len(raw)), "rows": int(len(log)),
            "crop": [int(crop.start), int(crop.stop)],
            "steps": {"remove_spikes": {"spikes": spikes, "missing": missing},
                      "erpm_to_rad_s": {"pole_pairs": POLE_PAIRS},
                      "imu_lag": {"lag": int(used), "peak": float(peak)},
                      "airborne": {"dropped": int(len(raw) - len(log))}},
            "repeats": counts}
    return ImportedFlight(path.stem, log, meta)


def import_all(root: Path, stems: Optional[Sequence[str]] = None) -> list[ImportedFlight]:
    """Every raw flight under ``root/raw`` (or those of ``stems``), checked against its
    checksum. A flight whose lag correlation is weak (< WEAK_PEAK) takes the median lag of
    the others and is flagged (``imu_lag_weak``)."""
    raw = Path(root) / "raw"
    sums = read_checksums(raw)
    names = [n for n in sorted(sums) if n.endswith(".parquet")
             and (stems is None or Path(n).stem in stems)]
    digests = verify(raw, names)
    flights = [import_flight(raw / n, digests[n]) for n in names]
    strong = [f.meta["imu_lag_found"] for f in flights if f.meta["imu_lag_peak"] >= WEAK_PEAK]
    out = []
    for f, n in zip(flights, names):
        weak = f.meta["imu_lag_peak"] < WEAK_PEAK
        if weak and strong:
            f = import_flight(raw / n, digests[n], lag=int(np.median(strong)))
        out.append(ImportedFlight(f.stem, f.log, {**f.meta, "imu_lag_weak": bool(weak)}))
    return out


def cross_check(root: Path, lags: Mapping[str, int], max_shift: int = MAX_LAG) -> list:
    """Our rotor speeds against the authors' processed files (processed/*.csv, checked
    against their SHA256SUMS), on the rows they share: the processed rows name their raw
    row (first column). Per file: the shift k (samples) at which their speeds best match
    our unshifted ones (theirs at i ~ ours at raw row i + k), the median relative
    difference there, and our imu_lag (``lags``: {flight stem: imu_lag}). Their time
    alignment moved the rows too, so k mixes their motor lag with that alignment."""
    proc = Path(root) / "processed"
    if not (proc / "SHA256SUMS").exists():
        return []
    names = sorted(n for n in read_checksums(proc) if n.endswith(".csv"))
    verify(proc, names)
    out = []
    for name in names:
        stem = Path(name).stem
        if stem not in lags:
            continue
        theirs = pd.read_csv(proc / name)
        raw = pd.read_parquet(Path(root) / "raw" / f"{stem}.parquet")
        ours = erpm_to_rad_s(remove_spikes(raw[list(ERPM)].to_numpy(float))[0])
        rows = theirs.iloc[:, 1].to_numpy(int)
        speeds = theirs[[f"{m}_rads" for m in MOTORS]].to_numpy(float)
        best = (0, np.inf)
        for k in range(-max_shift, max_shift + 1):
            j = rows + k
            ok = (j >= 0) & (j < len(ours))
            rel = float(np.median(np.abs(ours[j[ok]] - speeds[ok]) / np.abs(speeds[ok])))
            if rel < best[1]:
                best = (k, rel)
        out.append({"file": name, "rows": int(len(theirs)), "best_shift": int(best[0]),
                    "median_rel_diff": best[1], "imu_lag": int(lags[stem])})
    return out
