"""Live progress: a study's line, its ETA, its job markers, the log it leaves, the ETA check."""

from __future__ import annotations

import io
import json
import os
import time

import pytest

from benchmarks.eta_quality import score, samples
from knode_bench.records.progress import (Progress, StudyProgress, clock, finished_jobs,
                                          tree_rss_bytes, watch_study)

pytestmark = pytest.mark.unit


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_eta_is_the_running_mean_or_the_last_runs_costs():
    t = FakeClock()
    alike = StudyProgress("s", ["a", "b", "c", "d"], stream=io.StringIO(), clock_fn=t)
    assert alike.eta() != alike.eta()  # nan before the first job ends
    t.now = 10.0
    alike.update({"a": "ok"})
    assert alike.eta() == pytest.approx(30.0)  # 3 jobs left at 10 s each
    t.now = 0.0
    weighted = StudyProgress("s", ["a", "b", "c"], {"a": 1.0, "b": 1.0, "c": 8.0},
                             stream=io.StringIO(), clock_fn=t)
    t.now = 10.0
    weighted.update({"a": "ok"})
    assert weighted.eta() == pytest.approx(90.0)  # 9 cost units left, 10 s per unit
    weighted.update({"b": "failed", "zzz": "ok"})  # unknown jobs are not this study's
    assert weighted.failures == 1 and len(weighted.done) == 2


def test_eta_takes_the_recent_pace():
    """The start-up (workers, compiling) that the first jobs pay is not spread over the
    jobs left: after a slow first job, the pace of the next ones sets the ETA; later, the
    pace of the latest quarter of the jobs done does."""
    t = FakeClock()
    p = StudyProgress("s", ["a", "b", "c", "d"], stream=io.StringIO(), clock_fn=t)
    t.now = 10.0
    p.update({"a": "ok"})
    t.now = 12.0
    p.update({"b": "ok"})
    assert p.eta() == pytest.approx(4.0)  # 2 s per job since the first; not 12 s / 2 * 2
    for t.now in (20.0, 30.0):  # polls with nothing new
        p.update({})
    t.now = 40.0
    p.update({"c": "ok"})  # the latest quarter of 3 done: the third, 12 s to 40 s
    assert p.eta() == pytest.approx(28.0)


def test_without_a_terminal_a_plain_line_at_most_every_30_s():
    t, out = FakeClock(), io.StringIO()
    p = StudyProgress("grid", ["a", "b", "c"], stream=out, clock_fn=t)
    for now, done in ((0.0, {}), (5.0, {"a": "ok"}), (31.0, {"b": "ok"}), (40.0, {"c": "ok"})):
        t.now = now
        p.update(done, final=now == 40.0)
    lines = out.getvalue().splitlines()
    assert len(lines) == 3  # at 0 s, 31 s and the final one; not at 5 s
    assert lines[-1] == "[progress] grid: 3/3 jobs (100%), 0 failed, elapsed 0:40, ETA 0:00"
    assert "\r" not in out.getvalue()


def test_flight_progress_logs_lines_without_a_terminal():
    out = io.StringIO()
    p = Progress("fly", stream=out, log_every=0.0)
    p(1, 4, "x")
    p(4, 4)
    assert out.getvalue().splitlines() == ["[fly] 1/4 (25%) x", "[fly] 4/4 (100%)"]


def test_finished_jobs_reads_final_markers_written_since(tmp_path):
    for name, status in (("old", "ok"), ("new", "ok"), ("bad", "failed"), ("run", "running")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "job.json").write_text(json.dumps({"status": status}))
    past = time.time() - 100
    os.utime(tmp_path / "old" / "job.json", (past, past))
    seen = finished_jobs(tmp_path, time.time() - 10, {})
    assert seen == {"new": "ok", "bad": "failed"}
    assert finished_jobs(tmp_path / "absent", 0.0, {}) == {}


def test_watch_study_ends_with_a_final_line_and_a_memory_peak(tmp_path):
    out = io.StringIO()
    with watch_study(StudyProgress("w", ["j"], stream=out), tmp_path, poll=0.05) as w:
        (tmp_path / "j").mkdir()
        (tmp_path / "j" / "job.json").write_text(json.dumps({"status": "ok"}))
    assert out.getvalue().splitlines()[-1].startswith("[progress] w: 1/1 jobs (100%), 0 failed")
    assert w.peak_rss >= tree_rss_bytes() // 4 > 0


def test_clock():
    assert (clock(59.6), clock(61), clock(3725), clock(float("nan"))) == ("1:00", "1:01",
                                                                         "1:02:05", "?")


def test_eta_quality_scores_samples_from_a_quarter_on():
    log = ["[progress] s: 0/4 jobs (0%), 0 failed, elapsed 0:00, ETA ?",
           "[progress] s: 1/4 jobs (25%), 0 failed, elapsed 0:30, ETA 1:30",  # left 90: exact
           "[progress] s: 2/4 jobs (50%), 0 failed, elapsed 1:00, ETA 2:00",  # left 60: +100 %
           "noise", "[progress] s: 4/4 jobs (100%), 0 failed, elapsed 2:00, ETA 0:00"]
    rows = samples(log)["s"]
    assert score(rows) == (120.0, 2, 1)
