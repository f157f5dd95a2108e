"""Paper Table I from the sample-complexity studies' tables: normalised DTW and training
time per data fraction, for each (model, draw, budget) variant a study ran."""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
import pandas as pd

from reports.tables import FRACTIONS, Study, metrics_wide, nominal_dtw

VARIANT = ("job_model", "subsample", "budget")  # a Table I variant: model, draw, budget


def table1_variants(sample: Study) -> list[tuple[str, str, str]]:
    """The (model, subsample, budget) variants a sample-complexity study ran, in the sweep's
    order (tables of older runs have no subsample/budget: those read as '')."""
    m = sample.metrics
    if m.empty:
        return []
    keys = m.assign(**{k: m[k].fillna("") if k in m else "" for k in VARIANT[1:]})
    order = sample.jobs.set_index("job")["order"] if "order" in sample.jobs else None
    if order is not None:
        keys = keys.assign(_order=keys["job"].map(order)).sort_values("_order", kind="stable")
    return list(dict.fromkeys(tuple(str(v) for v in row)
                              for row in keys[list(VARIANT)].itertuples(index=False)))


def table1(sample: Study, closed: Study, baseline: str = "nominal",
           radii: Sequence[float] = (3.0, 4.0), speed: float = 1.0,
           variant: Optional[tuple[str, str, str]] = None) -> pd.DataFrame:
    """Table I: per fraction, normalised DTW [%] (median, IQR over seeds) per radius and
    the training time [s]; NaN + status where no run is behind a cell. ``variant``: only
    that (model, subsample, budget)'s runs (table1_variants)."""
    base = nominal_dtw(closed, baseline)
    m = sample.metrics
    if variant is not None and len(m):
        for key, value in zip(VARIANT, variant):
            column = m[key].fillna("") if key in m else pd.Series("", index=m.index)
            m = m[column == value]
    wide = metrics_wide(m, ["dtw_3d", "diverged", "train_seconds"])
    rows = []
    for frac in FRACTIONS:
        row: dict = {"fraction": frac}
        times = []
        for r in radii:
            sel = wide[np.isclose(wide["data_fraction"], frac) & np.isclose(wide["radius"], r)
                       & np.isclose(wide["speed"], speed)] if len(wide) else wide
            nom = base.get(("circle", r, speed), np.nan)
            vals = 100 * sel["dtw_3d"].to_numpy(float) / nom if len(sel) else np.array([])
            vals = vals[np.isfinite(vals)]
            key = f"r{int(r)}"
            if len(vals):
                row[key], row[f"{key}_q25"], row[f"{key}_q75"] = (
                    np.median(vals), *np.percentile(vals, [25, 75]))
            else:
                row[key] = row[f"{key}_q25"] = row[f"{key}_q75"] = np.nan
            row[f"{key}_n"] = len(vals)
            row[f"{key}_status"] = ("ok" if len(vals) else "no nominal run" if np.isnan(nom)
                                    else "missing")
            if len(sel) and "train_seconds" in sel:
                times.extend(sel["train_seconds"].dropna().tolist())
        row["train_s"] = float(np.median(times)) if times else np.nan
        rows.append(row)
    return pd.DataFrame(rows)
