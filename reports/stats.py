"""Interval estimates for the report: a two-stage bootstrap over grid cells and seeds.

One statistics module for every section (the grids, Table I, the physical analog). The
data are *per-cell samples*: for each grid cell (trajectory, radius, speed), the values of
the runs in it (one per training seed; for the physical analog one per run), e.g. a
model's DTW divided by nominal's in that cell.

The headline statistic is the paper's improvement, ``100 (1 - median_c(med_s a) /
median_c(med_s b))`` % (medians over seeds s within a cell, then over cells c; b = 1 for an
improvement over nominal). Its interval comes from a two-stage bootstrap: draw the cells
with replacement (the grid is a sample of the flights a user may fly), then, in every drawn
cell, draw its runs with replacement (stratified by cell, as rliable's stratified bootstrap
draws the runs of each task: Agarwal et al., "Deep RL at the edge of the statistical
precipice", NeurIPS 2021). A comparison of two models draws the *same* cells for both
(paired by cell) and each model's runs independently (their seeds are separate trainings).
The interval is the percentile interval of the replicates.

The *probability of improvement* ``P(A < B)`` is rliable's: over cells, the probability that
a run of A drawn at random has a lower error than one of B (ties count one half), averaged
over the cells; against nominal (b = 1), the fraction of A's runs below 1 per cell.

Everything is deterministic for a given ``seed`` (an explicit ``numpy`` generator).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

REPLICATES = 2000  # bootstrap replicates: the 2.5/97.5 % quantiles move < 0.5 points at 2000
LEVEL = 0.95  # two-sided interval
SEED = 0  # the report's bootstrap generator (the report is a pure function of the tables)


@dataclass(frozen=True)
class Estimate:
    """A percentage with its bootstrap interval and the probability of improvement."""

    value: float  # % (the point estimate on the data as they are)
    lo: float  # % (lower end of the LEVEL interval)
    hi: float  # %
    p_better: float  # probability that A beats B on a random cell, in [0, 1]
    cells: int  # cells both samples have

    @property
    def finite(self) -> bool:
        return bool(np.isfinite(self.value))


NONE = Estimate(np.nan, np.nan, np.nan, np.nan, 0)


def _packed(samples: Sequence[Sequence[float]]) -> tuple[np.ndarray, np.ndarray]:
    """Per-cell samples -> (C, S) array with each cell's finite values first (NaN padding)
    and the count (C,) of finite values per cell."""
    clean = [np.asarray(s, dtype=float) for s in samples]
    clean = [s[np.isfinite(s)] for s in clean]
    width = max((len(s) for s in clean), default=0)
    out = np.full((len(clean), max(width, 1)), np.nan)
    for i, s in enumerate(clean):
        out[i, :len(s)] = s
    return out, np.array([len(s) for s in clean], dtype=int)


def _cell_medians(values: np.ndarray, counts: np.ndarray, cells: np.ndarray,
                  gen: np.random.Generator) -> np.ndarray:
    """Replicates (R, C') of per-cell medians over runs drawn with replacement inside each of
    the drawn cells ``cells`` (R, C')."""
    n = counts[cells]  # (R, C')
    draw = np.floor(gen.random((*cells.shape, values.shape[1])) * n[..., None]).astype(int)
    # a cell's draws come from its own first n values only (n >= 1 for every kept cell)
    picked = values[cells[..., None], draw]
    width = values.shape[1]
    if (counts == width).all():  # the usual case: every cell has every seed
        return np.median(picked, axis=2)
    # cells with fewer runs than the widest one: use only their first n draws
    mask = np.arange(width)[None, None, :] < n[..., None]
    return np.nanmedian(np.where(mask, picked, np.nan), axis=2)


def _p_better(a: np.ndarray, na: np.ndarray, b: Optional[np.ndarray],
              nb: Optional[np.ndarray]) -> float:
    """Mean over cells of P(run of A < run of B) (ties 1/2); b None: P(run of A < 1)."""
    probs = []
    for i in range(len(na)):
        x = a[i, :na[i]]
        y = np.ones(1) if b is None else b[i, :nb[i]]
        less = (x[:, None] < y[None, :]).mean()
        ties = (x[:, None] == y[None, :]).mean()
        probs.append(less + 0.5 * ties)
    return float(np.mean(probs)) if probs else float("nan")


def improvement(a: Sequence[Sequence[float]], b: Optional[Sequence[Sequence[float]]] = None,
                replicates: int = REPLICATES, level: float = LEVEL,
                seed: int = SEED) -> Estimate:
    """The improvement of A over B, % (see the module docstring), with its interval.

    Args:
        a: per-cell samples of A's error (C cells, any number of runs each).
        b: B's samples in the same cells (same order), or None for an improvement over an
            error of 1 (the samples are already ratios to the baseline's).
        replicates: bootstrap replicates; level: two-sided interval (0.95 = 95 %).
        seed: the bootstrap generator's seed.

    Cells where A (or B) has no finite value are left out of every statistic.
    """
    va, na = _packed(a)
    vb, nb = _packed(b) if b is not None else (None, None)
    keep = na > 0 if nb is None else (na > 0) & (nb > 0)
    if not keep.any():
        return NONE
    va, na = va[keep], na[keep]
    if vb is not None:
        vb, nb = vb[keep], nb[keep]
    gen = np.random.default_rng(seed)

    def stat(med_a: np.ndarray, med_b: Optional[np.ndarray]) -> np.ndarray:
        top = np.median(med_a, axis=-1)
        return 100.0 * (1.0 - top / (1.0 if med_b is None else np.median(med_b, axis=-1)))

    point = stat(np.nanmedian(va, axis=1), None if vb is None else np.nanmedian(vb, axis=1))
    cells = gen.integers(0, len(na), size=(int(replicates), len(na)))
    reps = stat(_cell_medians(va, na, cells, gen),
                None if vb is None else _cell_medians(vb, nb, cells, gen))
    tail = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(reps, [tail, 100.0 - tail])
    return Estimate(float(point), float(lo), float(hi), _p_better(va, na, vb, nb), int(len(na)))


def share_below(a: Sequence[Sequence[float]], threshold: float = 1.0,
                replicates: int = REPLICATES, level: float = LEVEL,
                seed: int = SEED) -> Estimate:
    """The share of cells, %, whose median over runs is below ``threshold`` (a model that
    beats nominal there, for ratios to nominal's error), with the two-stage bootstrap's
    interval (cells, then the runs in each); p_better: the mean over cells of the share of
    runs below the threshold. Cells without a finite value are left out."""
    va, na = _packed(a)
    keep = na > 0
    if not keep.any():
        return NONE
    va, na = va[keep], na[keep]
    gen = np.random.default_rng(seed)
    point = 100.0 * float(np.mean(np.nanmedian(va, axis=1) < threshold))
    cells = gen.integers(0, len(na), size=(int(replicates), len(na)))
    reps = 100.0 * np.mean(_cell_medians(va, na, cells, gen) < threshold, axis=1)
    tail = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(reps, [tail, 100.0 - tail])
    below = [float(np.mean(va[i, :na[i]] < threshold)) for i in range(len(na))]
    return Estimate(point, float(lo), float(hi), float(np.mean(below)), int(len(na)))


# --- paired runs (the physical analog: runs of two frameworks with the same run seed) -------

@dataclass(frozen=True)
class Ratio:
    """An error ratio A / B with its bootstrap interval; ``n``: the runs (pairs) it rests on."""

    value: float
    lo: float
    hi: float
    n: int

    @property
    def improvement(self) -> tuple[float, float, float]:
        """100 (1 - ratio) %, with the interval's ends swapped into (value, lo, hi) order."""
        return 100.0 * (1 - self.value), 100.0 * (1 - self.hi), 100.0 * (1 - self.lo)


NO_RATIO = Ratio(np.nan, np.nan, np.nan, 0)


def _finite_pairs(a: Sequence[float], b: Sequence[float],
                  clusters: Optional[Sequence[int]] = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    c = np.zeros(len(x), dtype=int) if clusters is None else np.asarray(clusters)
    if x.shape != y.shape or len(c) != len(x):
        raise ValueError(f"paired samples need one value each: {x.shape} vs {y.shape}"
                         f" ({len(c)} cluster labels)")
    ok = np.isfinite(x) & np.isfinite(y) & (y > 0)
    return x[ok], y[ok], c[ok]


def _interval(point: float, reps: np.ndarray, n: int, level: float) -> Ratio:
    tail = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(reps, [tail, 100.0 - tail])
    return Ratio(float(point), float(lo), float(hi), int(n))


def _draw_medians(r: np.ndarray, c: np.ndarray, replicates: int,
                  gen: np.random.Generator) -> np.ndarray:
    """Replicates of median(r): with one cluster, the pairs drawn with replacement; with
    several (e.g. training seeds), the clusters drawn first, then the pairs inside each
    drawn cluster (two stages, as reports.stats draws cells, then seeds)."""
    labels = np.unique(c)
    if len(labels) == 1:
        return np.median(r[gen.integers(0, len(r), size=(replicates, len(r)))], axis=1)
    members = [r[c == k] for k in labels]
    out = np.empty(replicates)
    for i, pick in enumerate(gen.integers(0, len(labels), size=(replicates, len(labels)))):
        out[i] = np.median(np.concatenate([m[gen.integers(0, len(m), size=len(m))]
                                           for m in (members[k] for k in pick)]))
    return out


def paired_ratio(a: Sequence[float], b: Sequence[float], replicates: int = REPLICATES,
                 level: float = LEVEL, seed: int = SEED,
                 clusters: Optional[Sequence[int]] = None) -> Ratio:
    """The median over pairs of a_i / b_i (pair i: the same run seed, so the same noise and
    gust draws), with the percentile interval of the pairs drawn with replacement; with
    ``clusters`` (a label per pair, e.g. the learned model's training seed), of the clusters
    drawn first and then the pairs in each. Pairs with a non-finite value (a failed run)
    are left out."""
    x, y, c = _finite_pairs(a, b, clusters)
    if not len(x):
        return NO_RATIO
    r = x / y
    gen = np.random.default_rng(seed)
    return _interval(float(np.median(r)), _draw_medians(r, c, int(replicates), gen), len(r),
                     level)


def geometric_mean_ratio(groups: Sequence[tuple], replicates: int = REPLICATES,
                         level: float = LEVEL, seed: int = SEED) -> Ratio:
    """exp(mean over groups of log(median paired ratio)) for groups (a, b) or (a, b,
    clusters): each group (scenario) weighs the same whatever its error scale, unlike a
    median over the pooled runs. Interval: every group redrawn as :func:`paired_ratio`
    draws it (stratified by group; the groups are the designed scenarios, not a sample of
    them). Groups without a finite pair are left out."""
    packed = [(x / y, c) for x, y, c in (_finite_pairs(*g) for g in groups) if len(x)]
    if not packed:
        return NO_RATIO
    gen = np.random.default_rng(seed)
    point = np.exp(np.mean([np.log(np.median(r)) for r, _ in packed]))
    logs = np.zeros(int(replicates))
    for r, c in packed:
        logs += np.log(_draw_medians(r, c, int(replicates), gen))
    return _interval(float(point), np.exp(logs / len(packed)), sum(len(r) for r, _ in packed),
                     level)


def pooled_ratio(groups_a: Sequence[Sequence[float]], groups_b: Sequence[Sequence[float]],
                 replicates: int = REPLICATES, level: float = LEVEL,
                 seed: int = SEED) -> Ratio:
    """median(A's runs of every group pooled) / median(B's, pooled): the paper's "combined
    median" (Sec. IV-C) and, with one group, its improvement of medians. Interval: each
    group's runs of A and of B drawn with replacement (stratified by group, the two
    frameworks independently). Non-finite runs are left out."""
    clean = lambda gs: [g[np.isfinite(g)] for g in (np.asarray(v, float) for v in gs)]  # noqa: E731
    ga, gb = clean(groups_a), clean(groups_b)
    if not sum(map(len, ga)) or not sum(map(len, gb)):
        return NO_RATIO
    gen = np.random.default_rng(seed)

    def draw(gs: list[np.ndarray]) -> np.ndarray:
        return np.concatenate([g[gen.integers(0, len(g), size=(int(replicates), len(g)))]
                               for g in gs if len(g)], axis=1)

    point = np.median(np.concatenate(ga)) / np.median(np.concatenate(gb))
    reps = np.median(draw(ga), axis=1) / np.median(draw(gb), axis=1)
    return _interval(float(point), reps, sum(map(len, ga)), level)
