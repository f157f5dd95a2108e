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
