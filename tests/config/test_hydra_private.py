"""The adapter to Hydra's private modules: every name and signature the suite uses.

These are not Hydra's public API, so a Hydra release may move or change them. This test
names what broke, in one place, instead of a sweep failing deep inside a launch.
"""

from __future__ import annotations

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

from knode_bench.config import hydra_private

pytestmark = pytest.mark.unit
ROOT = Path(__file__).resolve().parents[2]


def _params(fn) -> list[str]:
    return list(inspect.signature(fn).parameters)


def test_every_private_name_is_there_with_the_signature_we_call():
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.plugins.sweeper import Sweeper

    loader = hydra_private.ConfigLoaderImpl
    assert {"load_configuration", "load_sweep_config", "get_search_path"} <= set(dir(loader)), \
        "hydra._internal.config_loader_impl.ConfigLoaderImpl changed"
    assert _params(loader.__init__)[:2] == ["self", "config_search_path"]
    assert _params(loader.load_configuration)[:4] == ["self", "config_name", "overrides",
                                                      "run_mode"]
    overrides = OverridesParser.create().parse_overrides(["a=1", "b=x"])
    assert hydra_private.get_overrides_dirname(overrides, [], ",", "=") == "a=1,b=x"
    sweeper = hydra_private.BasicSweeper
    assert issubclass(sweeper, Sweeper)
    assert _params(sweeper.__init__)[1:3] == ["max_batch_size", "params"]
    jobs = sweeper.split_arguments(OverridesParser.create().parse_overrides(["a=1,2"]), None)
    assert [list(j) for j in jobs[0]] == [["a=1"], ["a=2"]]
    assert _params(hydra_private.detect_task_name) == ["calling_file", "calling_module"]
    assert len(_params(hydra_private.detect_calling_file_or_module_from_task_function)) == 1


def test_only_the_adapter_imports_hydra_private_modules():
    sources = [p for d in ("knode_bench", "tasks", "reports", "benchmarks", "hydra_plugins")
               for p in (ROOT / d).rglob("*.py")]
    users = sorted(str(p.relative_to(ROOT)) for p in sources if "hydra._internal" in p.read_text())
    assert users == ["knode_bench/config/hydra_private.py"]


def test_basic_sweeper_is_loaded_on_first_use_only():
    code = ("import sys, knode_bench.config.hydra_private as h\n"
            "print('hydra._internal.core_plugins.basic_sweeper' in sys.modules)\n"
            "h.BasicSweeper\n"
            "print('hydra._internal.core_plugins.basic_sweeper' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()
    assert out == ["False", "True"]
