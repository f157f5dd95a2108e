"""What each model's training data covers, against the flights it is judged on.

The train task writes each model's ``coverage.parquet``: long-form shares of its training
flights' samples (v_x, v_y, v_z in m/s, |a| in m/s^2) per histogram bin (variable, lo, hi,
share; the bins are the package's, evaluation/envelope.py). Here the same bins (read from
that table) count the evaluation flights: every nominal-MPC flight of the generalisation
study (its steps.parquet, 50 ms control steps; |a| is the norm of the central difference of
the flown velocity, as the package takes it on the 2 ms training records). The figure
overlays them per variable; the table gives the share of the evaluation samples that fall
in bins with no training sample at all (what the model has to extrapolate to).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from reports.headline import baseline
from reports.tables import Display, Study
from reports.text import fmt

VARIABLES = {"vx": "v_x [m/s]", "vy": "v_y [m/s]", "vz": "v_z [m/s]", "acc": "|a| [m/s^2]"}
EVALUATION = "evaluation flights"  # the label of the evaluation flights' histograms


def training_histograms(train: Study) -> pd.DataFrame:
    """Each trained model's histograms (its first seed's, from the first job that wrote
    any; a job that trained several seeds holds a histogram per seed): model, variable,
    lo, hi, share; empty when no job wrote any."""
    frames = []
    if train.ran and train.root is not None:
        ok = train.jobs[train.jobs["status"] == "ok"].sort_values(["model", "seed"])
        for model, jobs in ok.groupby("model", sort=False):
            for job in jobs["job"]:
                path = train.root / str(job) / "coverage.parquet"
                if path.exists():
                    frame = pd.read_parquet(path)
                    if "seed" in frame:
                        frame = frame[frame["seed"] == frame["seed"].min()]
                    frames.append(frame.assign(model=model))
                    break
    return (pd.concat(frames, ignore_index=True) if frames
            else pd.DataFrame(columns=["model", "variable", "lo", "hi", "share"]))


def _edges(hist: pd.DataFrame, variable: str) -> np.ndarray:
    bins = hist[hist["variable"] == variable].drop_duplicates(["lo", "hi"]).sort_values("lo")
    return np.append(bins["lo"].to_numpy(float), bins["hi"].to_numpy(float)[-1:])


def flight_histograms(study: Study, hist: pd.DataFrame) -> pd.DataFrame:
    """The study's baseline flights pooled, counted in ``hist``'s bins: variable, lo, hi,
    share (values beyond the edges in the end bins, as the package counts them)."""
    samples: dict[str, list[np.ndarray]] = {v: [] for v in VARIABLES}
    if study.ran and study.root is not None:
        jobs = study.jobs[(study.jobs["status"] == "ok")
                          & (study.jobs["model"] == baseline(study))]
        for job in jobs["job"]:
            path = study.root / str(job) / "steps.parquet"
            if not path.exists():
                continue
            steps = pd.read_parquet(path, columns=["t", "vx", "vy", "vz"])
            v = steps[["vx", "vy", "vz"]].to_numpy(float)
            if len(v) < 3:
                continue
            acc = np.linalg.norm(np.gradient(v, steps["t"].to_numpy(float), axis=0), axis=1)
            for name, column in (("vx", v[:, 0]), ("vy", v[:, 1]), ("vz", v[:, 2]),
                                 ("acc", acc)):
                samples[name].append(column)
    rows = []
    for name in VARIABLES:
        edges = _edges(hist, name)
        if len(edges) < 2 or not samples[name]:
            continue
        x = np.concatenate(samples[name])
        counts, _ = np.histogram(np.clip(x, edges[0], edges[-1]), edges)
        share = counts / max(1, counts.sum())
        rows += [{"variable": name, "lo": lo, "hi": hi, "share": float(s)}
                 for lo, hi, s in zip(edges[:-1], edges[1:], share)]
    return pd.DataFrame(rows, columns=["variable", "lo", "hi", "share"])


def same_data(hist: pd.DataFrame) -> list[tuple[list[str], pd.DataFrame]]:
    """The models grouped by identical histograms (the same training flights), in order:
    (models, their histograms)."""
    groups: list[tuple[list[str], pd.DataFrame]] = []
    for model in dict.fromkeys(hist["model"]):
        mine = hist[hist["model"] == model].sort_values(["variable", "lo"])
        for models, frame in groups:
            if len(frame) == len(mine) and np.allclose(frame["share"].to_numpy(float),
                                                       mine["share"].to_numpy(float)):
                models.append(model)
                break
        else:
            groups.append(([model], mine))
    return groups


def uncovered(train: pd.DataFrame, flights: pd.DataFrame) -> pd.DataFrame:
    """Per model and variable: the share (%) of the evaluation samples in bins where the
    model's training data has none."""
    rows = []
    for model, mine in train.groupby("model", sort=False):
        for name in VARIABLES:
            a = mine[mine["variable"] == name].set_index(["lo", "hi"])["share"]
            b = flights[flights["variable"] == name].set_index(["lo", "hi"])["share"]
            if a.empty or b.empty:
                continue
            empty = a.reindex(b.index).fillna(0.0) <= 0.0
            rows.append({"model": model, "variable": name,
                         "uncovered": 100.0 * float(b[empty].sum())})
    return pd.DataFrame(rows, columns=["model", "variable", "uncovered"])


def section(train: Study, closed: Study, fig_dir: Path, show: Display,
            plot: Callable) -> list[str]:
    """Markdown: the coverage figure (``plot``: reports.figures.coverage_histograms) and
    the uncovered-share table; [] when no training job wrote histograms."""
    hist = training_histograms(train)
    if hist.empty:
        return []
    flights = flight_histograms(closed, hist)
    series, colours = {}, {}
    for models, frame in same_data(hist):  # models trained on the same flights: one line
        label = " = ".join(show.label(m) for m in models)
        series[label], colours[label] = frame, show.colour(models[0])
    if not flights.empty:
        series[EVALUATION] = flights
    name = "coverage_histograms.png"
    plot(series, VARIABLES, fig_dir / name, EVALUATION, colours)
    lines = ["### Training data against the evaluation flights", "",
             f"Histograms of the training flights of each model of `{train.name}` (its first "
             "seed; `coverage.parquet`) and of every nominal-MPC flight of "
             f"`{closed.name}` (all families, radii, speeds and drags), in the same bins.", "",
             f"![coverage](figures/{name})", ""]
    gaps = uncovered(hist, flights) if not flights.empty else pd.DataFrame()
    if not gaps.empty:
        lines += ["Share of the evaluation flights' samples in bins where the model's "
                  "training data has no sample [%]:", "",
                  "| model | " + " | ".join(VARIABLES[v] for v in VARIABLES) + " |",
                  "|---" * (len(VARIABLES) + 1) + "|"]
        for model, mine in gaps.groupby("model", sort=False):
            by = mine.set_index("variable")["uncovered"]
            lines.append(f"| {show.label(model)} | "
                         + " | ".join(fmt(by.get(v, np.nan), 1) for v in VARIABLES) + " |")
        lines.append("")
    return lines
