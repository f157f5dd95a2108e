"""An exclusive lock per cache entry, so that concurrent workers build an artefact once.

``with exclusive(path):`` holds an advisory ``flock`` on ``<path>.lock`` (works across
processes on one machine and on shared filesystems that support POSIX locks, e.g. NFSv4 and
Lustre). Callers check for the artefact again inside the lock: the first worker builds it,
the others wait and then load it. Writes stay atomic (temporary file + rename), so a reader
outside the lock never sees half a file either.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path
from typing import Iterator


@contextlib.contextmanager
def exclusive(path: Path) -> Iterator[None]:
    """Hold the lock of ``path`` (the lock file ``<path>.lock`` is created if needed)."""
    lock = Path(f"{path}.lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)


@contextlib.contextmanager
def try_exclusive(path: Path) -> Iterator[bool]:
    """The lock of ``path`` if no one holds it: yields True when held, False (at once, not
    waiting) when another holder has it. For work that may be left to that holder (an
    ensemble member another process is training) without two waits crossing."""
    lock = Path(f"{path}.lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
