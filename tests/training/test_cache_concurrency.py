"""Concurrent workers on one model cache: every dataset and model is built once."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.integration

WORKER = """
import logging, sys
logging.basicConfig(level=logging.INFO, stream=sys.stderr)
from tests.conftest import compose_cfg
from knode_bench.experiments.common import build
cfg = compose_cfg("closed_loop", ["model=knode_extended", "model.training.epochs=3",
    "model.architecture.hidden=[4]", "model.data.duration=1.5",
    "model.data.train=[{radius:3.0,speed:1.0}]"])
model = build(cfg, "model")
print("layers", [w.shape for w, _ in model.layers])
"""


def test_two_workers_build_the_same_model_once(tmp_path):
    env = {**os.environ, "KNODE_BENCH_CACHE": str(tmp_path / "cache")}
    procs = [subprocess.Popen([sys.executable, "-c", WORKER], cwd=ROOT, env=env, text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [e[-2000:] for _, e in outs]
    logs = "".join(err for _, err in outs)
    assert logs.count("not cached yet: generating it") == 1, logs[-3000:]
    assert logs.count("is not built yet for this training setup") == 1, logs[-3000:]
    assert all("layers [(4, 3), (3, 4)]" in out for out, _ in outs)
    models = list((tmp_path / "cache" / "models").glob("*.npz"))
    assert len(models) == 1 and not list((tmp_path / "cache").rglob("*.tmp"))
