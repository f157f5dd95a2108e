"""The l4casadi comparison of make bench says in one line why it is not measured when
l4casadi is absent (it is a bench-only extra, built by make bench-extra)."""

from __future__ import annotations

import sys

import pytest

pytestmark = pytest.mark.unit


def test_absent_l4casadi_is_one_line(monkeypatch, capsys):
    from benchmarks.l4casadi_bench import bench_l4casadi

    monkeypatch.setitem(sys.modules, "l4casadi", None)  # import fails as when not installed
    bench_l4casadi()
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1 and out[0].startswith("l4casadi: not measured (")
    assert "make bench-extra" in out[0]
