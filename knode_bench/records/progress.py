"""Live progress for long work, drawn by tqdm: one flight or training (:class:`Progress`) and
one study of the pipeline (:class:`StudyProgress`, fed by :func:`watch_study`).

On a terminal, a tqdm bar redrawn in place; without one (CI, a log file), a plain line at
most every ``log_every`` seconds and at the end, so that a log is not one line of carriage
returns. A study's line reads its jobs' ``job.json`` markers as they are written (any
launcher, any lane): jobs done/total, failures, elapsed time and an ETA: the cost of the
jobs still to run (their seconds in the study's last run, ``jobs.parquet``; alike where
there is none) at the recent pace (:meth:`StudyProgress.eta`).
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from pathlib import Path
from typing import Mapping, Optional, Sequence, TextIO

from tqdm import tqdm

LOG_EVERY = 30.0  # s: at most one plain progress line this often without a terminal
WINDOW_S = 10.0  # s: the shortest window the ETA's pace is taken over
RECENT = 0.25  # share of the cost done (the latest) that the ETA's pace is taken over


def _is_tty(stream: TextIO) -> bool:
    return bool(getattr(stream, "isatty", lambda: False)())


def clock(seconds: float) -> str:
    """Seconds as h:mm:ss or m:ss ('?' when unknown)."""
    if seconds != seconds or seconds < 0:  # nan
        return "?"
    s = int(round(seconds))
    h, m = divmod(s, 3600)
    return f"{h}:{m // 60:02d}:{m % 60:02d}" if h else f"{m // 60}:{m % 60:02d}"


class Progress:
    """Progress of one piece of work (a flight's steps, a training's epochs) on stderr."""

    def __init__(self, label: str, enabled: bool = True, log_every: float = 10.0,
                 stream: Optional[TextIO] = None) -> None:
        self.label, self.enabled = label, enabled
        self.stream = stream or sys.stderr
        self.tty = _is_tty(self.stream)
        self.every = float(log_every)  # s, without a terminal
        self._last, self._bar = 0.0, None

    def __call__(self, done: int, total: int, extra: Optional[str] = None) -> None:
        if not self.enabled:
            return
        if self.tty:
            if self._bar is None:
                self._bar = tqdm(total=total, desc=self.label, file=self.stream, leave=True,
                                 dynamic_ncols=True, mininterval=0.5)
            self._bar.set_postfix_str(extra or "", refresh=False)
            self._bar.update(done - self._bar.n)
            if done >= total:
                self._bar.close()
                self._bar = None
            return
        now = time.perf_counter()
        if now - self._last < self.every and done < total:
            return
        self._last = now
        tail = f" {extra}" if extra else ""
        print(f"[{self.label}] {done}/{total} ({100 * done / total:.0f}%){tail}",
              file=self.stream, flush=True)


class StudyProgress:
    """One study's line: jobs done/total, failures, elapsed, ETA.

    ``weights``: each job's expected cost (its seconds in the study's last run, by job
    name); the ETA is the cost of the jobs left at the pace of those done (:meth:`eta`),
    the running mean where every job costs the same. ``clock_fn`` gives the time (s; tests pass their own).
    """

    def __init__(self, label: str, jobs: list[str], weights: Optional[Mapping[str, float]] = None,
                 stream: Optional[TextIO] = None, log_every: float = LOG_EVERY,
                 clock_fn=time.monotonic) -> None:
        self.label, self.jobs = label, list(jobs)
        known = {j: float(w) for j, w in (weights or {}).items() if w == w and w > 0}
        mean = (sum(known.values()) / len(known)) if known else 1.0
        self.cost = {j: known.get(j, mean) for j in self.jobs}
        self.stream = stream or sys.stderr
        self.tty, self.every, self.clock = _is_tty(self.stream), float(log_every), clock_fn
        self.start = self.clock()
        self.done: dict[str, str] = {}  # job -> status
        self._trail: list[tuple[float, float]] = []  # (time, cost done) at each update
        self._last = -float("inf")
        self._bar = (tqdm(total=len(self.jobs), desc=label, file=self.stream, leave=True,
                          dynamic_ncols=True, bar_format="{desc}: {n_fmt}/{total_fmt} "
                          "{bar} {postfix}") if self.tty else None)

    @property
    def failures(self) -> int:
        return sum(1 for s in self.done.values() if s != "ok")

    def eta(self) -> float:
        """Seconds left (nan before the first job ends): the cost left at the recent pace,
        that of the latest ``RECENT`` of the cost done (over at least ``WINDOW_S``). A study's
        first jobs pay its start-up and often its trainings (launching workers, building
        and compiling the models), and the jobs after them run at another pace; at the
        pace since the start while the window holds no end."""
        now = self.clock()
        done = sum(self.cost[j] for j in self.done)
        left = sum(c for j, c in self.cost.items() if j not in self.done)
        # from when the cost done first reached its level before the latest share
        level = max((c for _, c in self._trail if c <= (1 - RECENT) * done), default=None)
        then = next(((t, c) for t, c in self._trail if c == level), None)
        back = [(t, c) for t, c in self._trail if t <= now - WINDOW_S]
        if back and (then is None or now - then[0] < WINDOW_S):
            then = back[-1]
        if then is not None and done > then[1] and now > then[0]:
            return (now - then[0]) * left / (done - then[1])
        return (now - self.start) * left / done if done > 0 else float("nan")

    def line(self) -> str:
        n, total = len(self.done), len(self.jobs)
        return (f"[progress] {self.label}: {n}/{total} jobs ({100 * n / max(total, 1):.0f}%), "
                f"{self.failures} failed, elapsed {clock(self.clock() - self.start)}, "
                f"ETA {clock(self.eta())}")

    def update(self, finished: Mapping[str, str], final: bool = False) -> None:
        """Record the jobs seen finished ({job: status}) and redraw or log."""
        self.done.update({j: s for j, s in finished.items() if j in self.cost})
        self._trail.append((self.clock(), sum(self.cost[j] for j in self.done)))
        if self._bar is not None:
            self._bar.set_postfix_str(f"{self.failures} failed · {clock(self.clock() - self.start)}"
                                      f" elapsed · ETA {clock(self.eta())}", refresh=False)
            self._bar.update(len(self.done) - self._bar.n)
            if final:
                self._bar.close()
            return
        now = self.clock()
        if final or now - self._last >= self.every:
            self._last = now
            print(self.line(), file=self.stream, flush=True)


def finished_jobs(sweep_dir: Path, since: float, seen: dict[str, str]) -> dict[str, str]:
    """Jobs whose ``job.json`` in ``sweep_dir/<job>/`` was written at or after ``since``
    (epoch s) with a final status, added to ``seen`` ({job: status}; read once each)."""
    try:
        entries = list(os.scandir(sweep_dir))
    except OSError:
        return seen
    for entry in entries:
        if entry.name in seen or not entry.is_dir():
            continue
        marker = Path(entry.path) / "job.json"
        try:
            if marker.stat().st_mtime < since:
                continue
            status = json.loads(marker.read_text()).get("status")
        except (OSError, ValueError):
            continue  # not written yet, or being replaced
        if status in ("ok", "failed"):
            seen[entry.name] = str(status)
    return seen


def tree_rss_bytes(pid: Optional[int] = None) -> int:
    """Resident memory of a process and all its descendants now, bytes (Linux /proc;
    0 where it cannot be read)."""
    pid = os.getpid() if pid is None else pid
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            for line in Path(f"/proc/{p}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1]) * 1024
                    break
            for task in Path(f"/proc/{p}/task").iterdir():
                todo += [int(c) for c in (task / "children").read_text().split()]
        except (OSError, ValueError):
            continue
    return total


class watch_study:
    """``with watch_study(progress, sweep_dir):`` polls the study's job markers every
    ``poll`` s in a thread, feeding ``progress``, and samples the resident memory of this
    process and its workers (``peak_rss``, bytes); the last update is final."""

    def __init__(self, progress: StudyProgress, sweep_dir: Path, poll: float = 2.0) -> None:
        self.progress, self.sweep_dir, self.poll = progress, Path(sweep_dir), poll
        self.since = time.time() - 1.0  # a marker's mtime resolution
        self.seen: dict[str, str] = {}
        self.peak_rss = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _tick(self, final: bool = False) -> None:
        self.peak_rss = max(self.peak_rss, tree_rss_bytes())
        self.progress.update(finished_jobs(self.sweep_dir, self.since, self.seen), final)

    def _run(self) -> None:
        while not self._stop.wait(self.poll):
            self._tick()

    def __enter__(self) -> "watch_study":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()
        self._tick(final=True)


def summary_table(rows: Sequence[dict]) -> str:
    """The closing table: per study its wall time, jobs, failures and peak resident memory
    (the pipeline and its workers, MiB)."""
    head = f"{'study':28s} {'status':8s} {'wall':>9s} {'jobs':>6s} {'launched':>8s} " \
           f"{'failed':>6s} {'peak RSS':>9s}"
    lines = ["", head, "-" * len(head)]
    for r in rows:
        rss = r.get("peak_rss_mb")
        rss = f"{rss:.0f} MiB" if isinstance(rss, float) and rss == rss else "-"
        lines.append(f"{r['study']:28s} {str(r.get('status')):8s} "
                     f"{clock(float(r.get('seconds', float('nan')))):>9s} "
                     f"{int(r.get('jobs', 0)):6d} {int(r.get('launched', 0)):8d} "
                     f"{int(r.get('failures', 0) or 0):6d} {rss:>9s}")
    return "\n".join(lines)
