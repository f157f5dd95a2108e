"""Flight logs: the parquet schema a real (or simulated) Crazyflie flight is read from.

Two versions; the version is stored in the parquet file's metadata (pandas ``attrs``:
``{"flight_log": {"version": 2, ...}}``); a file without it is version 1, read unchanged.

Version 1, one row per motion-capture frame as the base station handled it:

    column            unit     required  meaning
    t                 s        yes       time the frame was received and the command sent;
                                         strictly increasing
    x, y, z           m        yes       position, world frame, z up
    qx, qy, qz, qw    1        yes       attitude, unit quaternion (scalar last)
    vx, vy, vz        m/s      no        velocity estimate (else estimated from positions)
    p, q, r           rad/s    no        body rates (gyro)
    ax_cmd, ay_cmd,   m/s^2    yes       acceleration command sent at t (world frame,
    az_cmd                               gravity excluded), held until the next row

Version 2 (a vehicle whose rotor speeds are logged: real flights, RotorPy), one row per
sample; what v1 requires except the acceleration command, plus:

    column            unit     required  meaning
    omega1..omega4    rad/s    yes       rotor speeds, in the vehicle's motor numbering
    motor_cmd1..4     1        no        motor commands, 0-1
    vbat              V        no        battery voltage
    ax_cmd...az_cmd   m/s^2    no        (as in v1)

and per-flight metadata under ``attrs["flight_log"]``: ``source`` (file), ``sha256``,
``steps`` (each processing step with the rows it changed) and ``imu_lag`` (samples).

Other columns are kept but ignored (logs from ``plant=rotorpy_se3`` add ``true_*`` columns
with the simulator's state). Reading validates the file and raises :class:`FlightLogError`
with one line naming the file and the column: missing columns, non-numeric values, NaNs,
non-monotonic or duplicated time, and values whose size suggests other units.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
import pandas as pd

TIME = "t"
POSITION = ("x", "y", "z")
ATTITUDE = ("qx", "qy", "qz", "qw")
VELOCITY = ("vx", "vy", "vz")
BODY_RATES = ("p", "q", "r")
COMMAND = ("ax_cmd", "ay_cmd", "az_cmd")
ROTOR_SPEEDS = ("omega1", "omega2", "omega3", "omega4")
MOTOR_COMMANDS = ("motor_cmd1", "motor_cmd2", "motor_cmd3", "motor_cmd4")
BATTERY = "vbat"
VERSIONS = (1, 2)
META_KEY = "flight_log"  # attrs key of the version and the per-flight metadata
REQUIRED: tuple[str, ...] = (TIME, *POSITION, *ATTITUDE, *COMMAND)
OPTIONAL: tuple[str, ...] = (*VELOCITY, *BODY_RATES)
REQUIRED_V2: tuple[str, ...] = (TIME, *POSITION, *ATTITUDE, *ROTOR_SPEEDS)
OPTIONAL_V2: tuple[str, ...] = (*VELOCITY, *BODY_RATES, *COMMAND, *MOTOR_COMMANDS, BATTERY)
UNITS: dict[str, str] = {TIME: "s", **{c: "m" for c in POSITION}, **{c: "1" for c in ATTITUDE},
                         **{c: "m/s" for c in VELOCITY}, **{c: "rad/s" for c in BODY_RATES},
                         **{c: "m/s^2" for c in COMMAND}, **{c: "rad/s" for c in ROTOR_SPEEDS},
                         **{c: "1" for c in MOTOR_COMMANDS}, BATTERY: "V"}

# sizes beyond which a column is probably in other units: (limit, hint)
UNIT_HINTS: dict[str, tuple[float, str]] = {
    **{c: (100.0, "m (millimetres?)") for c in POSITION},
    **{c: (20.0, "m/s (mm/s?)") for c in VELOCITY},
    **{c: (35.0, "rad/s (deg/s?)") for c in BODY_RATES},
    **{c: (60.0, "m/s^2 (cm/s^2, or gravity included in g units?)") for c in COMMAND},
    **{c: (1e4, "rad/s (RPM or ERPM?)") for c in ROTOR_SPEEDS},
    **{c: (1.0 + 1e-9, "a command in 0-1 (PWM counts?)") for c in MOTOR_COMMANDS},
    BATTERY: (30.0, "V (mV?)"),
}


class FlightLogError(ValueError):
    """A flight log that does not follow the schema; the message names file and column."""


def log_version(frame: pd.DataFrame) -> int:
    """The schema version of ``frame`` (its attrs; none: 1)."""
    return int(frame.attrs.get(META_KEY, {}).get("version", 1))


def log_meta(frame: pd.DataFrame) -> dict:
    """The per-flight metadata of a v2 log (source, sha256, steps, imu_lag), {} for v1."""
    return dict(frame.attrs.get(META_KEY, {}))


def validate_log(frame: pd.DataFrame, source: str) -> pd.DataFrame:
    """Check ``frame`` against the schema of its version; returns it (same rows)."""
    version = log_version(frame)
    if version not in VERSIONS:
        raise FlightLogError(f"{source}: flight-log version {version} is unknown; allowed: "
                             f"{', '.join(map(str, VERSIONS))}")
    required, optional = (REQUIRED, OPTIONAL) if version == 1 else (REQUIRED_V2, OPTIONAL_V2)
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise FlightLogError(f"{source}: missing column(s) {', '.join(missing)}; required "
                             f"(v{version}): {', '.join(required)} (optional: "
                             f"{', '.join(optional)})")
    present = [c for c in required + optional if c in frame.columns]
    for col in present:
        if not pd.api.types.is_numeric_dtype(frame[col]):
            raise FlightLogError(f"{source}: column {col} is not numeric ({frame[col].dtype}); "
                                 f"expected numbers in {UNITS[col]}")
        bad = np.flatnonzero(~np.isfinite(frame[col].to_numpy(dtype=float)))
        if len(bad):
            raise FlightLogError(f"{source}: column {col} has {len(bad)} NaN/inf value(s), "
                                 f"first at row {bad[0]}")
    if len(frame) < 3:
        raise FlightLogError(f"{source}: column t has {len(frame)} rows; need at least 3")
    t = frame[TIME].to_numpy(dtype=float)
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0]) + 1
        kind = "duplicated" if dt[i - 1] == 0 else "decreasing"
        raise FlightLogError(f"{source}: column t is not strictly increasing ({kind} at row "
                             f"{i}: t={t[i]} after {t[i - 1]}); expected seconds, one row "
                             "per frame in time order")
    if np.median(dt) > 0.5:
        raise FlightLogError(f"{source}: column t steps by {np.median(dt):g} per row "
                             "(median); expected seconds (milliseconds or microseconds?)")
    for col, (limit, unit) in UNIT_HINTS.items():
        if col in frame.columns and np.max(np.abs(frame[col].to_numpy(float))) > limit:
            raise FlightLogError(f"{source}: column {col} reaches "
                                 f"{np.max(np.abs(frame[col].to_numpy(float))):g}; expected "
                                 f"{unit}")
    norm = np.linalg.norm(frame[list(ATTITUDE)].to_numpy(float), axis=1)
    if np.max(np.abs(norm - 1.0)) > 1e-2:
        i = int(np.argmax(np.abs(norm - 1.0)))
        raise FlightLogError(f"{source}: columns {', '.join(ATTITUDE)} are not a unit "
                             f"quaternion (norm {norm[i]:.3g} at row {i}); expected "
                             "[qx, qy, qz, qw], scalar last (Euler angles?)")
    return frame


def read_log(path: Path) -> pd.DataFrame:
    """Read and validate one flight log (parquet)."""
    path = Path(path)
    if not path.exists():
        raise FlightLogError(f"{path}: flight log not found; allowed: a parquet file with "
                             f"columns {', '.join(REQUIRED)}")
    try:
        frame = pd.read_parquet(path)
    except Exception as exc:  # pyarrow errors for a non-parquet file
        raise FlightLogError(f"{path}: not a readable parquet file ({type(exc).__name__})") from exc
    return validate_log(frame, str(path))


def write_log(frame: pd.DataFrame, path: Path, meta: Optional[dict] = None) -> Path:
    """Validate and write a flight log atomically (the schema by example). ``meta``: a v2
    log's per-flight metadata (source, sha256, steps, imu_lag); given, the log is v2."""
    from knode_bench.records.tables import write_parquet

    if meta is not None:
        frame = frame.copy()
        frame.attrs[META_KEY] = {**meta, "version": 2}
    validate_log(frame, str(path))
    write_parquet(frame, Path(path))
    return Path(path)
