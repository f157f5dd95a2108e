"""docs/extending.md, executed as written: a toy residual model, a toy 3-D trajectory and a
toy study from a directory outside the repo run as a sweep and reach the report under the
model's own label, with no file of the repository edited."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.integration
DOC = ROOT / "docs" / "extending.md"
BLOCK = re.compile(r"<!-- (file: (?P<path>\S+)|run) -->\n```\w*\n(?P<body>.*?)```", re.S)


def doc_blocks() -> tuple[dict[str, str], list[str]]:
    files, runs = {}, []
    for m in BLOCK.finditer(DOC.read_text()):
        if m.group("path"):
            files[m.group("path")] = m.group("body")
        else:
            runs.append(m.group("body"))
    return files, runs


def git_status() -> str:
    return subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True,
                          text=True).stdout


def test_extending_walkthrough_runs_from_outside_the_repo(tmp_path):
    files, runs = doc_blocks()
    assert {"toy_ext/linear.py", "toy_ext/tilted.py", "conf/model/linear.yaml",
            "conf/traj/tilted_circle.yaml", "conf/experiment/toy_study.yaml"} <= set(files)
    assert len(runs) == 1
    for rel, body in files.items():
        path = tmp_path / "my_ext" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(body)
    before = git_status()
    env = {**os.environ, "KNODE_BENCH_CACHE": str(tmp_path / "cache"),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    proc = subprocess.run(["bash", "-ec", runs[0]], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = pd.read_parquet(tmp_path / "my_ext" / "studies" / "toy_study" / "jobs.parquet")
    assert len(jobs) == 4 and (jobs["status"] == "ok").all(), jobs[["job", "error"]]
    assert set(jobs["model"]) == {"nominal", "linear"}
    report = (tmp_path / "my_ext" / "report" / "REPORT.md").read_text()
    assert "## Toy: a linear residual on a tilted circle" in report
    rows = [ln for ln in report.splitlines() if ln.startswith("| linear-residual MPC | tilted_circle")]
    assert len(rows) == 2, report[-2000:]  # two cells, under the model's own label
    assert git_status() == before  # nothing in the repository was written or edited


def test_toy_trajectory_is_3d_at_the_commanded_speed(tmp_path):
    files, _ = doc_blocks()
    (tmp_path / "toy_ext").mkdir()
    for rel in ("toy_ext/__init__.py", "toy_ext/tilted.py"):
        (tmp_path / rel).write_text(files[rel])
    sys.path.insert(0, str(tmp_path))
    try:
        from toy_ext.tilted import TiltedCircle

        s = TiltedCircle(3.0, 1.25, tilt_deg=20.0).sample(np.linspace(3.0, 20.0, 500))
        assert np.allclose(np.linalg.norm(s.vel, axis=1), 1.25, atol=1e-6)
        assert np.ptp(s.pos[:, 2]) > 1.5  # the height changes along the path
        with pytest.raises(ValueError, match=r"traj.tilt_deg=75 is invalid; allowed: a number "
                                             r"in \[0, 60\] \(deg\)"):
            TiltedCircle(3.0, 1.0, tilt_deg=75)
    finally:
        sys.path.remove(str(tmp_path))
        for mod in [m for m in sys.modules if m.startswith("toy_ext")]:
            del sys.modules[mod]
