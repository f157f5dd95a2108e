"""Real flights (the nano-drone benchmark's raw files, read from KNODE_BENCH_REAL_DATA).

Needs the real files. Without them the tests skip, unless KNODE_BENCH_REQUIRE_REAL=1
(CI sets it), where they fail. They store and compare aggregates only."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.conftest import compose_cfg

pytestmark = pytest.mark.integration

DATA = Path(os.environ.get("KNODE_BENCH_REAL_DATA", "data/nanodrone-sysid"))
# the published naive row (Busetto et al. 2026; the dataset README): MAE at h = 1, 10, 50
PUBLISHED_HOLD = {"position": (0.0143, 0.1430, 0.6797), "velocity": (0.0329, 0.3182, 1.4749),
                  "rotation": (0.0071, 0.0692, 0.3041)}
PUBLISHED_HOLD_SUM = {"position": 17.79, "velocity": 38.92, "rotation": 8.21}


@pytest.fixture(scope="module")
def real_root() -> Path:
    if not (DATA / "raw" / "SHA256SUMS").exists():
        if os.environ.get("KNODE_BENCH_REQUIRE_REAL") == "1":
            pytest.fail(f"the real flights are missing at {DATA.resolve()}: set "
                        "KNODE_BENCH_REAL_DATA (KNODE_BENCH_REQUIRE_REAL=1 requires them)")
        pytest.skip("needs the real flights (KNODE_BENCH_REAL_DATA)")
    return DATA


def _multistep(root, model, tmp_path, *extra):
    from knode_bench.experiments.multistep import run_multistep

    cfg = compose_cfg("multistep", [f"model={model}", f"plant.root={root}", "bootstrap=50",
                                    f"output_dir={tmp_path / model / str(abs(hash(extra)))}",
                                    "progress=false", *extra])
    return run_multistep(cfg)


def test_seed_free_predictors_do_not_depend_on_the_seed(real_root, tmp_path):
    """The real_flights study runs hold and the physics rows for seed 0 only: their
    predictions (every value) are the same for another seed; only the bootstrap draws
    with the seed."""
    for model in ("hold", "physics_rates_held"):
        a = _multistep(real_root, model, tmp_path, "seed=0", "horizon=10")["metrics"]
        b = _multistep(real_root, model, tmp_path, "seed=2", "horizon=10")["metrics"]
        assert a["value"].equals(b["value"]), model


def test_import_counts_and_cross_check(real_root, tmp_path):
    from knode_bench.experiments.import_flights import run_import

    cfg = compose_cfg("import_flights", [f"source.root={real_root}",
                                         f"output_dir={tmp_path}", "progress=false"])
    out = run_import(cfg)
    table, cross = out["flights"], out["cross_check"]
    assert len(table) == 21
    # the README: whole-row repeats from 0.5 % to 26 % per flight
    assert 0.3 <= table.repeats_row_pct.min() <= 1.0 and 20 <= table.repeats_row_pct.max() <= 30
    assert table.imu_lag.abs().max() <= 5
    # our rotor speeds against the authors' processing of three square flights
    assert len(cross) == 3 and (cross.median_rel_diff < 0.01).all()


def test_hold_row_is_the_published_naive_row(real_root, tmp_path):
    """Import sanity: the hold row within 10 % of the published naive row."""
    iv = _multistep(real_root, "hold", tmp_path)["intervals"]
    est = iv.set_index(["metric", "horizon"])["estimate"]
    for m, values in PUBLISHED_HOLD.items():
        for h, pub in zip((1, 10, 50), values):
            assert abs(est[(f"mae_{m}", h)] / pub - 1) <= 0.10, (m, h, est[(f"mae_{m}", h)], pub)
        assert abs(est[(f"mae_{m}", -1)] / PUBLISHED_HOLD_SUM[m] - 1) <= 0.10


def test_rates_held_physics_is_the_published_physics_row(real_root, tmp_path):
    """The rates-held physics within 30 % of the published physics row at h = 10, 50, and
    its body-rate errors equal the hold row's (the published physics row's do too)."""
    published = {"position": (0.0126, 0.1269), "velocity": (0.0570, 0.5781),
                 "rotation": (0.0205, 0.2544)}
    held = _multistep(real_root, "physics_rates_held", tmp_path)["intervals"]
    hold = _multistep(real_root, "hold", tmp_path)["intervals"]
    est = held.set_index(["metric", "horizon"])["estimate"]
    for m, values in published.items():
        for h, pub in zip((10, 50), values):
            assert abs(est[(f"mae_{m}", h)] / pub - 1) <= 0.30, (m, h, est[(f"mae_{m}", h)], pub)
    rate = lambda t: t[t.metric == "mae_body_rate"].estimate.to_numpy()  # noqa: E731
    assert (rate(held) == rate(hold)).all()
