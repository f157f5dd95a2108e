"""A progress line for long work (flights, training): shared by tasks and training (a leaf)."""

from __future__ import annotations

import sys
import time
from typing import Optional


class Progress:
    """A single self-overwriting progress line on stderr, at most every 0.5 s."""

    def __init__(self, label: str, enabled: bool = True) -> None:
        self.label, self.enabled, self._last = label, enabled, 0.0

    def __call__(self, done: int, total: int, extra: Optional[str] = None) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self._last < 0.5 and done < total):
            return
        self._last = now
        tail = f" {extra}" if extra else ""
        end = "\n" if done >= total else ""
        print(f"\r[{self.label}] {done}/{total} ({100 * done / total:.0f}%){tail}",
              end=end, file=sys.stderr, flush=True)
