"""A progress line for long work (flights, training): shared by tasks and training (a leaf)."""

from __future__ import annotations

import sys
import time
from typing import Optional, TextIO


class Progress:
    """Progress on stderr: one self-overwriting line at most every 0.5 s on a terminal; in a
    log (not a terminal) one full line at most every ``log_every`` seconds and at the end,
    so that a log file is not one line of carriage returns."""

    def __init__(self, label: str, enabled: bool = True, log_every: float = 10.0,
                 stream: Optional[TextIO] = None) -> None:
        self.label, self.enabled, self._last = label, enabled, 0.0
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = 0.5 if self.tty else float(log_every)  # s

    def __call__(self, done: int, total: int, extra: Optional[str] = None) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self._last < self.every and done < total):
            return
        self._last = now
        tail = f" {extra}" if extra else ""
        line = f"[{self.label}] {done}/{total} ({100 * done / total:.0f}%){tail}"
        if self.tty:
            print(f"\r{line}", end="\n" if done >= total else "", file=self.stream, flush=True)
        else:
            print(line, file=self.stream, flush=True)
