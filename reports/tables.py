"""Report numbers from study tables: grid cells, headline improvements, Table I.

Everything here is a pure function of the parquet tables that ``collect_study`` writes
(``jobs.parquet``, ``metrics.parquet``); nothing is re-run. A cell with no ``ok`` run
behind it is never filled in: :func:`cell_values` reports it with its status (``failed``,
``diverged`` or ``missing``) and a NaN value, and :func:`headline` counts such cells
instead of hiding them.

Definitions (paper Sec. IV-B). A grid cell is (trajectory, radius, speed). A learned model's
*normalised error* in a cell is its DTW divided by nominal's in the same cell (open loop:
the same recorded flight; closed loop: nominal MPC's flight of the same reference), the
median over seeds. An *improvement* of A over B is ``100 (1 - median(A) / median(B))`` %,
medians over cells; over nominal, ``B = 1``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Sequence

import numpy as np
import pandas as pd

from reports import stats

CELL = ("traj", "radius", "speed")
FRACTIONS = (0.0625, 0.125, 0.25, 0.5, 1.0)

# The paper's numbers (Chee, Jiahao, Hsieh, RA-L 2022), percent unless noted.
PAPER = {
    "open_gp_vs_nominal": (80.0, "Sec. IV-B: both models beat nominal by over 80 %"),
    "open_knode_vs_nominal": (80.0, "Sec. IV-B: both models beat nominal by over 80 %"),
    "open_knode_vs_gp": (19.1, "Sec. IV-B: KNODE vs GP, overall median"),
    "open_knode_vs_gp_lemniscate": (45.5, "Sec. IV-B: KNODE vs GP on lemniscates"),
    "closed_knode_vs_nominal": (60.2, "Sec. IV-B / abstract: KNODE-MPC vs nominal MPC"),
    "closed_knode_vs_gp": (67.8, "Sec. IV-B: KNODE-MPC vs GP-MPC"),
}
BAND = 10.0  # percentage points: a measured value "within" a point claim of the paper's


def is_threshold(key: str) -> bool:
    """Whether a headline claim is a threshold ("over 80 %": open loop against nominal) rather
    than a point value to be met within BAND."""
    return key.startswith("open") and key.endswith("vs_nominal")


PAPER_TABLE1 = {  # Table I: normalised DTW [%] at r = 3, 4 m; training time [s]
    "r3": (102.7, 76.6, 63.4, 42.0, 26.2),
    "r4": (101.0, 85.0, 53.5, 29.5, 28.9),
    "train_s": (876.0, 955.0, 1103.0, 1426.0, 1890.0),
}


class MissingCell(LookupError):
    """A report cell was asked for that has no successful run behind it."""


@dataclass(frozen=True)
class Study:
    """One study's tables (empty frames when the study has not been run) and its metadata
    (``study.parquet``: title, scope, report section, baseline/rival/primary models)."""

    name: str
    jobs: pd.DataFrame
    metrics: pd.DataFrame
    root: Optional[Path] = None
    meta: dict = field(default_factory=dict)

    @property
    def ran(self) -> bool:
        return len(self.jobs) > 0

    @property
    def section(self) -> str:
        return str(self.meta.get("section") or self.name)

    def models(self) -> list[str]:
        """The job models (config option names) in the order the sweep lists them."""
        if not self.ran:
            return []
        jobs = self.jobs.sort_values("order") if "order" in self.jobs else self.jobs
        return list(dict.fromkeys(jobs["model"].dropna()))


def load_study(root: Path, name: str) -> Study:
    """Read <root>/<name>/{jobs,metrics,study}.parquet (empty when absent)."""
    base = Path(root) / name
    jobs = pd.read_parquet(base / "jobs.parquet") if (base / "jobs.parquet").exists() \
        else pd.DataFrame(columns=["status", "model", *CELL, "seed"])
    metrics = pd.read_parquet(base / "metrics.parquet") if (base / "metrics.parquet").exists() \
        else pd.DataFrame(columns=["model", "job_model", *CELL, "seed", "metric", "value"])
    meta = {}
    if (base / "study.parquet").exists():
        row = pd.read_parquet(base / "study.parquet").iloc[0].to_dict()
        meta = {k: v for k, v in row.items() if v is not None and not (
            isinstance(v, float) and np.isnan(v))}
    return Study(name, jobs, metrics, base, meta)


def override_value(job: str, key: str) -> Optional[str]:
    """The value of ``key`` in a job's directory name (``key=<value>,...``), or None."""
    for part in str(job).split(","):
        name, _, value = part.lstrip("+").partition("=")
        if name == key:
            return value
    return None


def override_values(study: Study, key: str) -> list[str]:
    """The values of a swept ``key`` a study ran, in its sweep's order."""
    if not study.ran:
        return []
    jobs = study.jobs.sort_values("order") if "order" in study.jobs else study.jobs
    found = [override_value(j, key) for j in jobs["job"].dropna()]
    found += [override_value(o.replace(" ", ","), key) for o in jobs["overrides"].dropna()] \
        if "overrides" in jobs else []
    return list(dict.fromkeys(v for v in found if v))


def where_override(study: Study, key: str, value: str) -> Study:
    """The study's jobs and metrics whose job has ``key=value``."""
    from dataclasses import replace

    def mine(df: pd.DataFrame) -> pd.DataFrame:
        if df.empty or "job" not in df:
            return df
        return df[[override_value(j, key) == value for j in df["job"]]]
    return replace(study, jobs=mine(study.jobs), metrics=mine(study.metrics))


def discover(root: Path) -> dict[str, Study]:
    """Every study under root (a directory with a jobs.parquet), in the metadata's order."""
    found = [load_study(root, p.parent.name) for p in sorted(Path(root).glob("*/jobs.parquet"))]
    found.sort(key=lambda st: (float(st.meta.get("order", 1e9)), st.name))
    return {st.name: st for st in found}


@dataclass(frozen=True)
class Display:
    """How the report names and colours each model, from the models' own ``display`` blocks
    (carried in every study's jobs.parquet); a model without one is shown by its name."""

    labels: dict
    mpc_labels: dict
    colours: dict
    recipes: dict = field(default_factory=dict)  # "paper" (the paper's method) or "variant"
    differs: dict = field(default_factory=dict)  # a variant: how it differs from the paper

    def is_paper(self, model: str) -> bool:
        return self.recipes.get(model) == "paper"

    def label(self, model: str) -> str:
        return self.labels.get(model) or model

    def mpc_label(self, model: str) -> str:
        return self.mpc_labels.get(model) or self.label(model)

    def colour(self, model: str) -> Optional[str]:
        return self.colours.get(model)


def display(studies: Sequence[Study]) -> Display:
    tables: dict[str, dict] = {k: {} for k in ("label", "mpc_label", "colour", "recipe",
                                              "differs")}
    for st in studies:
        if not st.ran or "label" not in st.jobs:
            continue
        for row in st.jobs.dropna(subset=["model"]).to_dict("records"):
            for key, table in tables.items():
                value = row.get(key)
                if isinstance(value, str) and value:
                    table.setdefault(row["model"], value)
    return Display(tables["label"], tables["mpc_label"], tables["colour"], tables["recipe"],
                   tables["differs"])


def metrics_wide(metrics: pd.DataFrame, names: Sequence[str]) -> pd.DataFrame:
    """One row per (job, model) with the named metrics as columns."""
    if metrics.empty:
        return pd.DataFrame(columns=["job", "model", "job_model", *CELL, "seed", *names])
    sub = metrics[metrics["metric"].isin(names)]
    keys = ["job", "model", "job_model", *CELL, "seed", "data_fraction"]
    wide = sub.pivot_table(index=keys, columns="metric", values="value", aggfunc="first")
    return wide.reset_index()


def _status(study: Study, model: str, cell: tuple) -> str:
    """'failed' or 'missing' for a cell without ok runs of this model, from jobs.parquet."""
    jobs = study.jobs
    if jobs.empty:
        return "missing"
    sel = jobs[(jobs["model"] == model) & (jobs["traj"] == cell[0])
               & np.isclose(jobs["radius"].astype(float), cell[1])
               & np.isclose(jobs["speed"].astype(float), cell[2])]
    return "failed" if (sel["status"] == "failed").any() else "missing"


def _cell_key(cell: Sequence) -> tuple:
    """(traj, radius, speed) with radius and speed to 1e-9 (m, m/s): the grid's values."""
    return (str(cell[0]), round(float(cell[1]), 9), round(float(cell[2]), 9))


def _rows_by_cell(wide: pd.DataFrame) -> dict[tuple, np.ndarray]:
    """Row positions of ``wide`` per grid cell (one pass, in their order)."""
    groups: dict[tuple, list[int]] = {}
    for i, cell in enumerate(wide[list(CELL)].itertuples(index=False) if len(wide) else ()):
        groups.setdefault(_cell_key(cell), []).append(i)
    return {key: np.asarray(idx, dtype=int) for key, idx in groups.items()}


def _column(wide: pd.DataFrame, name: str) -> Optional[np.ndarray]:
    return wide[name].to_numpy(float) if name in wide else None


def cell_values(study: Study, model: str, cells: Sequence[tuple],
                normaliser: Optional["pd.Series"] = None,
                seed: Optional[int] = None, metric_name: str = "dtw_3d") -> pd.DataFrame:
    """Normalised error of model per cell: value (median over seeds), q25, q75, n, status,
    and values (the tuple of the seeds' normalised errors, for the bootstrap).

    ``metric_name``: ``dtw_3d`` (the paper's) or ``rmse`` (time-aligned). Open loop
    (normaliser None): the per-job ``<metric>_vs_nominal``. Closed loop: the metric over
    ``normaliser[cell]`` (nominal's in that cell). A diverged flight or a non-finite
    metric makes its seed count as failed, never as a number. ``seed``: that seed only.
    """
    ratio = f"{metric_name}_vs_nominal"
    wide = metrics_wide(study.metrics, [metric_name, ratio, "diverged"])
    wide = wide[(wide["model"] == model) & (wide["job_model"] == model)] if len(wide) else wide
    if seed is not None and len(wide):
        wide = wide[wide["seed"] == seed]
    rows_of = _rows_by_cell(wide)
    metric = _column(wide, ratio if normaliser is None else metric_name)
    diverged = _column(wide, "diverged")
    none = np.zeros(0, dtype=int)
    rows = []
    for cell in cells:
        idx = rows_of.get(_cell_key(cell), none)
        if not len(idx):
            vals = np.array([])
        elif metric is None:
            raise KeyError(ratio if normaliser is None else metric_name)
        else:
            vals = metric[idx] / (1.0 if normaliser is None else normaliser.get(cell, np.nan))
        bad = ~np.isfinite(vals)
        if diverged is not None and len(idx):
            bad |= np.nan_to_num(diverged[idx], nan=0.0) > 0
        good = vals[~bad]
        status = "ok" if len(good) else ("diverged" if len(vals) else _status(study, model, cell))
        q = np.percentile(good, [25, 50, 75]) if len(good) else (np.nan,) * 3
        rows.append({"traj": cell[0], "radius": cell[1], "speed": cell[2], "model": model,
                     "value": q[1], "q25": q[0], "q75": q[2], "n": len(good),
                     "n_bad": int(bad.sum()), "status": status, "values": tuple(good)})
    return pd.DataFrame(rows)


def nominal_dtw(study: Study, baseline: str = "nominal", metric: str = "dtw_3d") -> pd.Series:
    """The baseline's (nominal MPC's) DTW (or ``metric``) per cell (median over its runs; it
    is deterministic)."""
    wide = metrics_wide(study.metrics, [metric, "diverged"])
    wide = wide[wide["model"] == baseline] if len(wide) else wide
    if wide.empty or metric not in wide:
        return pd.Series(dtype=float)
    return wide.groupby(list(CELL))[metric].median()


def baseline_cells(study: Study, baseline: str = "nominal", metric: str = "rmse",
                   scale: float = 100.0) -> pd.DataFrame:
    """The baseline's own (absolute) error per grid cell: traj, radius, speed, value (the
    median over its runs of ``metric`` times ``scale``; default RMSE in cm), status."""
    per = nominal_dtw(study, baseline, metric)
    rows = []
    for cell in grid_cells(study):
        v = float(per.get(cell, np.nan)) * scale
        rows.append({"traj": cell[0], "radius": cell[1], "speed": cell[2], "value": v,
                     "status": "ok" if np.isfinite(v) else "missing"})
    return pd.DataFrame(rows, columns=["traj", "radius", "speed", "value", "status"])


SPLIT = ("rmse", "rmse_along", "rmse_cross")  # time-aligned error and its two parts, m


def error_split(study: Study) -> pd.DataFrame:
    """Per model (its own flights) and speed: the median over cells and seeds of the RMSE and
    of its along- and cross-track parts, cm (empty when the runs did not record them)."""
    m = study.metrics
    if m.empty or not set(SPLIT) <= set(m["metric"]):
        return pd.DataFrame(columns=["model", "speed", *SPLIT])
    sel = m[m["metric"].isin(SPLIT) & (m["model"] == m["job_model"])]
    wide = sel.pivot_table(index=["job", "model", "speed"], columns="metric", values="value",
                           aggfunc="first").reset_index()
    out = wide.groupby(["model", "speed"])[list(SPLIT)].median() * 100.0
    return out.reset_index()


def grid_cells(study: Study) -> list[tuple]:
    """Every (traj, radius, speed) the study's jobs cover (ok, failed or missing)."""
    jobs = study.jobs.dropna(subset=list(CELL))
    cells = {(str(t), float(r), float(s)) for t, r, s in jobs[list(CELL)].itertuples(index=False)}
    return sorted(cells)


def cell_lookup(values: pd.DataFrame, cell: tuple) -> float:
    """The value of one cell; raises MissingCell when no run is behind it."""
    row = values[(values["traj"] == cell[0]) & np.isclose(values["radius"], cell[1])
                 & np.isclose(values["speed"], cell[2])]
    if row.empty or row.iloc[0]["status"] != "ok":
        status = "missing" if row.empty else row.iloc[0]["status"]
        raise MissingCell(f"no successful run for {cell} ({status})")
    return float(row.iloc[0]["value"])


@dataclass(frozen=True)
class Headline:
    key: str
    paper: float
    measured: float  # %
    q25: float  # % (IQR of the improvement across cells)
    q75: float
    cells: int  # cells with a value
    expected: int  # cells in the grid
    note: str
    per_seed: tuple = ()  # the same improvement computed from each seed alone, %
    model: str = ""  # the model whose improvement this is
    dtw: stats.Estimate = stats.NONE  # the improvement in DTW, with its bootstrap interval
    rmse: stats.Estimate = stats.NONE  # the same improvement in time-aligned RMSE

    @property
    def complete(self) -> bool:
        return self.cells == self.expected


def _samples(values: pd.DataFrame, cells: Sequence) -> list[tuple]:
    """Each cell's per-seed values (empty where the cell has no ok run), in ``cells`` order."""
    by = {_cell_key(c): v for *c, v in values[[*CELL, "values"]].itertuples(index=False)}
    return [by.get(_cell_key(c), ()) for c in cells]


def _estimate(a: Optional[pd.DataFrame], b: Optional[pd.DataFrame]) -> stats.Estimate:
    """The bootstrap estimate of A's improvement over B (None: over nominal), over the cells
    of A (paired by cell)."""
    if a is None or "values" not in a:
        return stats.NONE
    cells = list(a[list(CELL)].itertuples(index=False))
    return stats.improvement(_samples(a, cells), None if b is None else _samples(b, cells))


def improvement(a: pd.DataFrame, b: Optional[pd.DataFrame], key: str, note: str,
                model: str = "", a_rmse: Optional[pd.DataFrame] = None,
                b_rmse: Optional[pd.DataFrame] = None, interval: bool = True) -> Headline:
    """100 (1 - median(a) / median(b)) over the cells both have; b None: over nominal. With
    the bootstrap interval of the DTW improvement and, given the RMSE cell values
    (``a_rmse``, ``b_rmse``), the RMSE improvement (``interval=False``: no bootstrap)."""
    ok_a = a[a["status"] == "ok"].set_index(list(CELL))["value"]
    if b is None:
        common = ok_a
        ratio_cells = ok_a.to_numpy(float)
        med = float(np.median(ratio_cells)) if len(common) else np.nan
    else:
        ok_b = b[b["status"] == "ok"].set_index(list(CELL))["value"]
        idx = ok_a.index.intersection(ok_b.index)
        common = ok_a.loc[idx]
        ratio_cells = (ok_a.loc[idx] / ok_b.loc[idx]).to_numpy(float)
        med = float(np.median(ok_a.loc[idx]) / np.median(ok_b.loc[idx])) if len(idx) else np.nan
    q = np.percentile(ratio_cells, [25, 75]) if len(ratio_cells) else (np.nan, np.nan)
    paper = PAPER[key][0] if key in PAPER else np.nan
    return Headline(key, paper, 100 * (1 - med), 100 * (1 - q[1]), 100 * (1 - q[0]),
                    len(common), len(a), note, model=model,
                    dtw=_estimate(a, b) if interval else stats.NONE,
                    rmse=(_estimate(a_rmse, b_rmse) if a_rmse is not None
                          and (b is None) == (b_rmse is None) else stats.NONE))


def solve_times(closed: Study) -> pd.DataFrame:
    """Per-step solve times [ms] of every ok closed-loop job, read from its steps.parquet."""
    if closed.jobs.empty or closed.root is None:
        return pd.DataFrame(columns=["model", "solve_time_ms"])
    frames = []
    for job in closed.jobs[closed.jobs["status"] == "ok"].itertuples():
        path = closed.root / str(job.job) / "steps.parquet"
        if path.exists():
            df = pd.read_parquet(path, columns=["solve_time_ms", "success"])
            df["model"] = job.model
            frames.append(df)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(
        columns=["model", "solve_time_ms"])
