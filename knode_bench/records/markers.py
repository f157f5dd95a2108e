"""Job markers and sweep info: the small JSON files a sweep's resume and tables key on.

``job.json`` (MARKER) is written last and atomically in a job's directory: its config hash,
status and identity. ``sweep.json`` (SWEEP_INFO) is written by the sweep callback in the
sweep directory: the study, its metadata and every job's overrides.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Optional

MARKER = "job.json"
SWEEP_INFO = "sweep.json"


def read_marker(job_dir: Path) -> Optional[dict]:
    """The job's marker, or None when there is none or it cannot be read."""
    try:
        return json.loads((Path(job_dir) / MARKER).read_text())
    except (OSError, ValueError):
        return None


def write_json_atomic(path: Path, record: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(record, fh, indent=2, default=str)
    os.replace(tmp, path)
