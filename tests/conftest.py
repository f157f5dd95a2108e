"""Shared fixtures: composed configs (Hydra compose API) and small physical objects."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from knode_bench.config.schema import register_configs
from knode_bench.physics.params import DragParams, VehicleParams

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"

os.environ.setdefault("KNODE_BENCH_CACHE", str(ROOT / ".cache" / "knode_bench"))
# Compiled code is keyed by content: every test shares one code cache, also those that give
# themselves an empty model cache (else each of them compiles every library again).
os.environ.setdefault("KNODE_BENCH_CODE_CACHE",
                      str(Path(os.environ["KNODE_BENCH_CACHE"]) / "casadi"))


def compose_cfg(config_name: str = "closed_loop", overrides: list[str] | None = None):
    """The config a command line with these overrides would get."""
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name=config_name, overrides=list(overrides or []))


@pytest.fixture
def vehicle() -> VehicleParams:
    return VehicleParams()


@pytest.fixture
def drag() -> DragParams:
    return DragParams()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


TIERS = ("unit", "integration", "golden", "slow")


def pytest_collection_modifyitems(config, items):
    """Every test belongs to a tier (markers in pyproject.toml): unit, integration, golden
    or slow; `make test` runs all but slow, `make test-all` everything."""
    untiered = [item.nodeid for item in items
                if not any(item.get_closest_marker(t) for t in TIERS)]
    if untiered:
        raise pytest.UsageError("tests without a tier marker (unit, integration, golden, slow): "
                                + ", ".join(untiered[:5]))
