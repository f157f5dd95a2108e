"""The report's statistics (reports/stats.py) on hand-made per-cell samples."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from reports import stats
from reports.tables import Display, Headline
from reports.text import differences, headline_rows, headline_section

pytestmark = pytest.mark.unit


def test_point_estimate_is_the_papers_improvement_of_medians():
    a = [(0.2, 0.3, 0.4), (0.5, 0.6, 0.7), (0.1, 0.1, 0.1)]  # cell medians 0.3, 0.6, 0.1
    est = stats.improvement(a)
    assert est.value == pytest.approx(100 * (1 - 0.3))
    b = [(1.0,), (2.0,), (0.5,)]  # medians 1, 2, 0.5 -> median 1
    assert stats.improvement(a, b).value == pytest.approx(100 * (1 - 0.3 / 1.0))
    assert est.cells == 3


def test_interval_contains_the_estimate_narrows_with_more_cells_and_is_deterministic():
    gen = np.random.default_rng(1)
    few = [tuple(gen.normal(0.5, 0.1, 3)) for _ in range(6)]
    many = [tuple(gen.normal(0.5, 0.1, 3)) for _ in range(200)]
    e_few, e_many = stats.improvement(few), stats.improvement(many)
    for e in (e_few, e_many):
        assert e.lo <= e.value <= e.hi
    assert (e_many.hi - e_many.lo) < 0.5 * (e_few.hi - e_few.lo)
    assert stats.improvement(few) == e_few  # same seed, same numbers
    assert stats.improvement(few, seed=5) != e_few


def test_identical_runs_give_a_zero_width_seed_stage_and_cells_only_spread():
    same = [(0.4, 0.4, 0.4)] * 10  # every cell and seed alike: no spread anywhere
    e = stats.improvement(same)
    assert e.lo == pytest.approx(60.0) and e.hi == pytest.approx(60.0)


def test_probability_of_improvement():
    assert stats.improvement([(0.5, 0.5), (0.9,)]).p_better == 1.0  # all below nominal
    assert stats.improvement([(0.5, 2.0)]).p_better == 0.5
    # against B: in cell 1 A always wins, in cell 2 never, ties count one half
    a, b = [(1.0, 1.0), (3.0,), (2.0,)], [(2.0,), (1.0,), (2.0,)]
    assert stats.improvement(a, b).p_better == pytest.approx((1 + 0 + 0.5) / 3)


def test_cells_without_a_finite_value_are_left_out_paired_by_cell():
    a = [(0.5,), (np.nan,), (), (0.7,)]
    b = [(1.0,), (1.0,), (1.0,), (np.nan,)]
    e = stats.improvement(a, b)
    assert e.cells == 1 and e.value == pytest.approx(50.0)
    assert stats.improvement([(), (np.nan,)]) is stats.NONE


def _head(model: str, key: str, measured: float, rmse: float, paper: float = 60.2) -> Headline:
    est = stats.Estimate(measured, measured - 5, measured + 5, 0.7, 10)
    r = stats.Estimate(rmse, rmse - 5, rmse + 5, 0.7, 10)
    return Headline(key, paper, measured, measured - 9, measured + 9, 10, 10,
                    f"closed loop, {model}", model=model, dtw=est, rmse=r)


SHOW = Display({"kp": "KNODE, paper recipe", "v": "KNODE"}, {}, {},
               {"kp": "paper", "gp": "paper", "v": "variant"}, {"v": "velocity only"})


def test_headline_rows_say_where_rmse_disagrees_and_show_the_interval():
    rows = headline_rows([_head("kp", "closed_knode_vs_nominal", 62.0, 20.0),
                          _head("kp", "closed_knode_vs_nominal", 62.0, 65.0)])
    assert "62.0 % [57.0, 67.0]" in rows[2] and "RMSE disagrees: lower" in rows[2]
    assert "disagrees" not in rows[3] and "within 10 points" in rows[3]


def test_the_papers_method_comes_first_and_each_variant_says_how_it_differs():
    heads = [_head("v", "closed_knode_vs_nominal", 90.0, 90.0),
             _head("kp", "closed_knode_vs_nominal", 5.0, 30.0)]
    text = "\n".join(headline_section(heads, SHOW))
    first, _, rest = text.partition("### Our variants")
    assert "closed loop, kp" in first and "closed loop, v |" not in first
    assert "closed loop, v" in rest and "differs from the paper's recipe: velocity only" in rest
    known = {"nominal_rmse_1ms": "5 cm", "plant_drag": "PLANT", "knode_heading_span": "360 deg",
             "nominal_split_1ms": "along 3 cm",
             "gp_heading_span": "66 deg"}
    lines = differences(heads, SHOW, known, lambda m: f"note {m}", "v")
    assert any(line.startswith("- **closed loop, v**") and "5 cm" in line and "PLANT" in line
               for line in lines)
    # the direction is the row's own: v's 90 % lies above the paper's 60.2 %
    assert any("closed loop, v" in line and "is above the paper's" in line for line in lines)
    assert any("note kp" in line for line in lines)
    assert not any("note v" in line for line in lines)  # variants are described above


def test_cell_values_carry_the_seeds_for_the_bootstrap(tmp_path):
    from reports.tables import Study, cell_values

    rows = [{"job": f"j{s}", "model": "m", "job_model": "m", "traj": "circle", "radius": 2.0,
             "speed": 1.0, "seed": s, "data_fraction": 1.0, "metric": metric, "value": v}
            for s, (d, r) in enumerate([(0.2, 0.3), (0.4, 0.5)])
            for metric, v in (("dtw_3d_vs_nominal", d), ("rmse_vs_nominal", r))]
    st = Study("s", pd.DataFrame({"status": ["ok"], "model": ["m"]}), pd.DataFrame(rows))
    dtw = cell_values(st, "m", [("circle", 2.0, 1.0)])
    rmse = cell_values(st, "m", [("circle", 2.0, 1.0)], metric_name="rmse")
    assert dtw.iloc[0]["values"] == (0.2, 0.4) and rmse.iloc[0]["values"] == (0.3, 0.5)


@pytest.mark.unit
def test_paired_ratio_median_of_pairs_and_failed_runs_left_out():
    from reports.stats import paired_ratio

    r = paired_ratio([1.0, 2.0, 3.0, np.nan], [2.0, 4.0, 6.0, 1.0])
    assert (r.value, r.lo, r.hi, r.n) == (0.5, 0.5, 0.5, 3)
    assert r.improvement == (50.0, 50.0, 50.0)
    noisy = paired_ratio([1.0, 1.2, 0.9, 1.1, 1.4], [2.0, 2.0, 2.0, 2.0, 2.0])
    assert noisy.lo <= noisy.value <= noisy.hi and noisy.lo < noisy.hi
    assert noisy == paired_ratio([1.0, 1.2, 0.9, 1.1, 1.4], [2.0] * 5)  # seeded: repeatable
    assert np.isnan(paired_ratio([np.nan], [1.0]).value)
    with pytest.raises(ValueError, match="paired"):
        paired_ratio([1.0, 2.0], [1.0])


@pytest.mark.unit
def test_geometric_mean_weighs_scenarios_alike_and_the_pooled_median_does_not():
    """Two scenarios whose baseline errors differ 10x: the method halves the error in the
    small one and doubles it in the large one. The geometric mean of the paired ratios is
    1 (no net effect); the paper's pooled median follows the large scenario's runs."""
    from reports.stats import geometric_mean_ratio, pooled_ratio

    base_small, base_large = np.array([1.0, 1.1, 1.2]), np.array([10.0, 11.0, 12.0, 13.0])
    groups = [(0.5 * base_small, base_small), (2.0 * base_large, base_large)]
    g = geometric_mean_ratio(groups)
    assert np.isclose(g.value, 1.0) and g.n == 7 and g.lo <= 1.0 <= g.hi + 1e-12
    pooled = pooled_ratio([a for a, _ in groups], [b for _, b in groups])
    both_a, both_b = np.concatenate([a for a, _ in groups]), np.concatenate([b for _, b in groups])
    assert np.isclose(pooled.value, np.median(both_a) / np.median(both_b))
    assert pooled.value > 1.5  # the large scenario's doubling dominates the pool
    one = pooled_ratio([[1.0, 2.0, 3.0]], [[2.0, 2.0, 2.0]])
    assert np.isclose(one.value, 1.0) and one.lo <= 1.0 <= one.hi
    assert np.isnan(geometric_mean_ratio([([np.nan], [1.0])]).value)
    assert np.isnan(pooled_ratio([[np.nan]], [[1.0]]).value)


@pytest.mark.unit
def test_paired_ratio_draws_training_seeds_first():
    """Three trained models, 30 runs each: runs of one model agree closely, the models
    differ. Drawn as runs, the median stays inside the middle model's runs; drawing the
    models first gives an interval as wide as their spread."""
    from reports.stats import paired_ratio

    gen = np.random.default_rng(3)
    per_model = np.repeat([0.6, 0.8, 1.0], 30) + 0.001 * gen.normal(size=90)
    clusters = np.repeat([0, 1, 2], 30)
    runs = paired_ratio(per_model, np.ones(90))
    models = paired_ratio(per_model, np.ones(90), clusters=clusters)
    assert runs.value == models.value and models.n == 90
    assert 0.79 < runs.lo and runs.hi < 0.81
    assert models.lo < 0.65 and models.hi > 0.95  # a draw of one model alone can happen
