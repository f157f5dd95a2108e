"""Flight logs: the parquet schema a real (or simulated) Crazyflie flight is read from.

One row per motion-capture frame as the base station handled it:

    column            unit     required  meaning
    t                 s        yes       time the frame was received and the command sent;
                                         strictly increasing
    x, y, z           m        yes       position, world frame, z up
    qx, qy, qz, qw    1        yes       attitude, unit quaternion (scalar last)
    vx, vy, vz        m/s      no        velocity estimate (else estimated from positions)
    p, q, r           rad/s    no        body rates (gyro)
    ax_cmd, ay_cmd,   m/s^2    yes       acceleration command sent at t (world frame,
    az_cmd                               gravity excluded), held until the next row

Other columns are kept but ignored (logs from ``plant=rotorpy_se3`` add ``true_*`` columns
with the simulator's state). Reading validates the file and raises :class:`FlightLogError`
with one line naming the file and the column: missing columns, non-numeric values, NaNs,
non-monotonic or duplicated time, and values whose size suggests other units.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

TIME = "t"
POSITION = ("x", "y", "z")
ATTITUDE = ("qx", "qy", "qz", "qw")
VELOCITY = ("vx", "vy", "vz")
BODY_RATES = ("p", "q", "r")
COMMAND = ("ax_cmd", "ay_cmd", "az_cmd")
REQUIRED: tuple[str, ...] = (TIME, *POSITION, *ATTITUDE, *COMMAND)
OPTIONAL: tuple[str, ...] = (*VELOCITY, *BODY_RATES)
UNITS: dict[str, str] = {TIME: "s", **{c: "m" for c in POSITION}, **{c: "1" for c in ATTITUDE},
                         **{c: "m/s" for c in VELOCITY}, **{c: "rad/s" for c in BODY_RATES},
                         **{c: "m/s^2" for c in COMMAND}}

# sizes beyond which a column is probably in other units: (limit, hint)
UNIT_HINTS: dict[str, tuple[float, str]] = {
    **{c: (100.0, "m (millimetres?)") for c in POSITION},
    **{c: (20.0, "m/s (mm/s?)") for c in VELOCITY},
    **{c: (35.0, "rad/s (deg/s?)") for c in BODY_RATES},
    **{c: (60.0, "m/s^2 (cm/s^2, or gravity included in g units?)") for c in COMMAND},
}


class FlightLogError(ValueError):
    """A flight log that does not follow the schema; the message names file and column."""


def validate_log(frame: pd.DataFrame, source: str) -> pd.DataFrame:
    """Check ``frame`` against the schema; returns it sorted columns-first (same rows)."""
    missing = [c for c in REQUIRED if c not in frame.columns]
    if missing:
        raise FlightLogError(f"{source}: missing column(s) {', '.join(missing)}; required: "
                             f"{', '.join(REQUIRED)} (optional: {', '.join(OPTIONAL)})")
    present = [c for c in REQUIRED + OPTIONAL if c in frame.columns]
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


def write_log(frame: pd.DataFrame, path: Path) -> Path:
    """Validate and write a flight log atomically (the schema by example)."""
    from knode_bench.records.tables import write_parquet

    validate_log(frame, str(path))
    write_parquet(frame, Path(path))
    return Path(path)
