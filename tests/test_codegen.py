"""Compiled CasADi functions are cached by content and give the virtual machine's numbers."""

from __future__ import annotations

import pytest

import casadi as ca
import numpy as np

from knode_bench import codegen

pytestmark = pytest.mark.unit


def test_compile_once_then_reuse(tmp_path, monkeypatch):
    monkeypatch.setenv("KNODE_BENCH_CACHE", str(tmp_path))
    monkeypatch.delenv("KNODE_BENCH_CODE_CACHE", raising=False)
    x = ca.SX.sym("x", 3)
    fn = ca.Function("cg_probe", [x], [ca.sin(x) * ca.sumsqr(x)])
    a = codegen.compiled(fn)
    libs = list((tmp_path / "casadi").glob("cg_probe_*.so"))
    assert len(libs) == 1
    mtime = libs[0].stat().st_mtime_ns
    b = codegen.compiled(fn)
    assert libs[0].stat().st_mtime_ns == mtime  # reused, not rebuilt
    v = np.array([0.3, -1.2, 2.0])
    np.testing.assert_allclose(np.array(a(v)).ravel(), np.array(fn(v)).ravel(), rtol=1e-14)
    np.testing.assert_allclose(np.array(b(v)).ravel(), np.array(fn(v)).ravel(), rtol=1e-14)
