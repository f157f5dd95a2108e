"""Report figures, drawn from the report tables only (matplotlib, Agg backend).

Labels and colours are passed in (``labels``/``colours`` mappings from model to text and
matplotlib colour): they come from each model's ``display`` block in the study tables, so
a new model appears under its own name without an edit here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

def _grid(df: pd.DataFrame) -> tuple[list, list, np.ndarray]:
    radii, speeds = sorted(df["radius"].unique()), sorted(df["speed"].unique())
    grid = np.full((len(radii), len(speeds)), np.nan)
    for row in df.itertuples():
        grid[radii.index(row.radius), speeds.index(row.speed)] = row.value
    return radii, speeds, grid


def _cells(ax, df: pd.DataFrame, radii: list, speeds: list, text: str, dark) -> None:
    """Write each cell's value (``text`` format); hatch and name the cells without a run."""
    for row in df.itertuples():
        r, s = radii.index(row.radius), speeds.index(row.speed)
        if row.status == "ok":
            ax.text(s, r, format(row.value, text), ha="center", va="center", fontsize=7,
                    color="w" if dark(row.value) else "k")
        else:
            ax.add_patch(plt.Rectangle((s - 0.5, r - 0.5), 1, 1, fill=False, hatch="xx",
                                       edgecolor="r"))
            ax.text(s, r, row.status, ha="center", va="center", fontsize=6, color="r")
    ax.set_xticks(range(len(speeds)), [f"{v:g}" for v in speeds])
    ax.set_yticks(range(len(radii)), [f"{v:g}" for v in radii])
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("radius [m]")


def heatmaps(values: Mapping[str, pd.DataFrame], title: str, path: Path,
             labels: Mapping[str, str], reference: pd.DataFrame | None = None,
             reference_title: str = "") -> Path:
    """Radius x speed heat maps of normalised DTW, one panel per (trajectory, model).

    ``reference``: the baseline's absolute error per cell (traj, radius, speed, value [cm],
    status), drawn as the first column on its own scale, so that a ratio can be read
    against the error it divides. Cells without a successful run are hatched and labelled
    with their status; nothing is interpolated.
    """
    trajs = sorted({t for df in values.values() for t in df["traj"]})
    models = list(values)
    extra = int(reference is not None)
    fig, axes = plt.subplots(len(trajs), len(models) + extra,
                             figsize=(4.6 * (len(models) + extra), 3.9 * len(trajs)),
                             squeeze=False, constrained_layout=True)
    norm = LogNorm(vmin=0.01, vmax=2.0)
    ref_im = None
    for i, traj in enumerate(trajs):
        if reference is not None:
            ax = axes[i, 0]
            df = reference[reference["traj"] == traj]
            radii, speeds, grid = _grid(df)
            finite = reference["value"].to_numpy(float)
            finite = finite[np.isfinite(finite)]
            top = float(finite.max()) if len(finite) else 1.0
            ref_im = ax.imshow(grid, origin="lower", cmap="magma", aspect="auto", vmin=0.0,
                               vmax=top)
            _cells(ax, df, radii, speeds, ".1f", lambda v: v < 0.5 * top)
            ax.set_title(f"{reference_title}, {traj}")
        for j, model in enumerate(models):
            ax = axes[i, j + extra]
            df = values[model][values[model]["traj"] == traj]
            radii, speeds, grid = _grid(df)
            im = ax.imshow(np.clip(grid, 0.01, 2.0), origin="lower", cmap="viridis", norm=norm,
                           aspect="auto")
            _cells(ax, df, radii, speeds, ".2f", lambda v: v < 0.3)
            ax.set_title(f"{labels.get(model, model)}, {traj}")
    if ref_im is not None:
        fig.colorbar(ref_im, ax=axes[:, 0], shrink=0.8, label=f"{reference_title} [cm]")
    fig.colorbar(im, ax=axes[:, extra:], shrink=0.8, label="DTW / nominal's DTW")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def trajectories_3d(flights: Mapping[str, pd.DataFrame], path: Path, labels: Mapping[str, str],
                    colours: Mapping[str, str], title: str, segment_s: float = 3.0) -> Path:
    """Fig. 5: the reference and each framework's flown path over the last segment_s s
    (left, control-step samples) and the position error over the whole flight (right)."""
    fig = plt.figure(figsize=(11, 5), constrained_layout=True)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    ref = next(iter(flights.values()))
    seg = ref[ref["t"] >= ref["t"].max() - segment_s]
    ax.plot(seg["ref_x"], seg["ref_y"], seg["ref_z"], "k--", lw=1, label="reference")
    for model, df in flights.items():
        part = df[df["t"] >= df["t"].max() - segment_s]
        ax.plot(part["x"], part["y"], part["z"], color=colours.get(model), lw=1.2,
                label=labels.get(model, model))
        err = np.linalg.norm(df[["x", "y", "z"]].to_numpy() - df[["ref_x", "ref_y", "ref_z"]]
                             .to_numpy(), axis=1)
        ax2.plot(df["t"], 100 * err, color=colours.get(model), label=labels.get(model, model))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("position error [cm]")
    ax2.set_yscale("log")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    ax.set_title(f"last {segment_s:g} s of the flight")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def solve_time_plot(times: pd.DataFrame, budget_ms: float, path: Path,
                    labels: Mapping[str, str]) -> Path:
    """Per-step solve-time distribution per framework across the closed-loop grid (in the
    order of ``labels``)."""
    models = [m for m in labels if m in set(times["model"])]
    fig, ax = plt.subplots(figsize=(7.5, 3.8), constrained_layout=True)
    data = [times.loc[times["model"] == m, "solve_time_ms"].to_numpy(float) for m in models]
    ax.boxplot(data, whis=(1, 99), showfliers=False)
    ax.set_xticks(range(1, len(models) + 1), [labels[m] for m in models])
    ax.axhline(budget_ms, color="r", ls="--", lw=1, label=f"real-time budget {budget_ms:g} ms")
    ax.set_yscale("log")
    ax.set_ylabel("solve time per MPC step [ms]")
    ax.set_title("whiskers: 1st-99th percentile")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def sample_complexity_plot(table: pd.DataFrame, paper: Mapping[str, Sequence[float]],
                           path: Path) -> Path:
    """Table I as a figure: normalised DTW vs data fraction, measured (IQR) and paper."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    x = table["fraction"].to_numpy(float)
    for key, colour in (("r3", "tab:blue"), ("r4", "tab:orange")):
        y = table[key].to_numpy(float)
        err = np.vstack([y - table[f"{key}_q25"].to_numpy(float),
                         table[f"{key}_q75"].to_numpy(float) - y])
        ax.errorbar(x, y, yerr=err, color=colour, marker="o", capsize=3,
                    label=f"measured, r = {key[1]} m")
        ax.plot(x, paper[key], color=colour, ls="--", marker="s", alpha=0.6,
                label=f"paper, r = {key[1]} m")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("fraction of training data")
    ax.set_ylabel("DTW / nominal MPC's [%]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax2.plot(x, table["train_s"], "o-", label="measured (this machine)")
    ax2.plot(x, paper["train_s"], "s--", alpha=0.6, label="paper")
    ax2.set_xscale("log", base=2)
    ax2.set_yscale("log")
    ax2.set_xlabel("fraction of training data")
    ax2.set_ylabel("training time [s]")
    ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def physical_bars(stats: pd.DataFrame, runs: pd.DataFrame, scenarios: Mapping[str, str],
                  frameworks: Sequence[str], labels: Mapping[str, str],
                  colours: Mapping[str, str], title: str, path: Path) -> Path:
    """Figs. 6-7: per scenario (name -> title), a bar per framework at the median planar
    DTW, whiskers at the 25th/75th percentiles, and every run as a dot (failed runs are not
    drawn)."""

    fig, axes = plt.subplots(1, len(scenarios), figsize=(3.6 * len(scenarios) + 0.6, 3.6),
                             squeeze=False, constrained_layout=True)
    rng = np.random.default_rng(0)  # jitter of the dots only
    for ax, scen in zip(axes[0], list(scenarios)):
        for i, model in enumerate(frameworks):
            row = stats[(stats["scenario"] == scen) & (stats["model"] == model)]
            if row.empty or not row["n"].iloc[0]:
                ax.text(i, 0, "no run", ha="center", va="bottom", fontsize=8)
                continue
            med, lo, hi = (float(row[c].iloc[0]) for c in ("median", "q25", "q75"))
            ax.bar(i, med, color=colours.get(model), alpha=0.55, width=0.6)
            ax.errorbar(i, med, yerr=[[med - lo], [hi - med]], color="k", capsize=5, lw=1.2)
            v = runs[(runs["scenario"] == scen) & (runs["model"] == model) & runs["ok"]]
            ax.scatter(i + rng.uniform(-0.18, 0.18, len(v)), v["dtw_planar"], s=12,
                       facecolors="none", edgecolors="k", linewidths=0.7, zorder=3)
        ax.set_xticks(range(len(frameworks)), [labels.get(m, m) for m in frameworks],
                      fontsize=8)
        ax.set_title(scenarios[scen], fontsize=9)
        ax.set_ylabel("planar DTW [m]")
        ax.set_ylim(bottom=0)
    fig.suptitle(f"{title}: median, 25th-75th percentile, every run")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def coverage_histograms(series: Mapping[str, pd.DataFrame], variables: Mapping[str, str],
                        path: Path, filled: str,
                        colours: Mapping[str, str | None] | None = None) -> Path:
    """One panel per variable: each series' shares per bin (long form: variable, lo, hi,
    share) as a step line in its colour (``colours``), the series named ``filled`` as a
    filled histogram behind them."""
    fig, axes = plt.subplots(1, len(variables), figsize=(4.2 * len(variables), 3.4),
                             squeeze=False, constrained_layout=True)
    for ax, (name, title) in zip(axes[0], variables.items()):
        for label, frame in series.items():
            bins = frame[frame["variable"] == name].sort_values("lo")
            if bins.empty:
                continue
            edges = np.append(bins["lo"].to_numpy(float), bins["hi"].to_numpy(float)[-1])
            share = 100.0 * bins["share"].to_numpy(float)
            if label == filled:
                ax.stairs(share, edges, fill=True, color="0.8", label=label)
            else:
                ax.stairs(share, edges, lw=1.4, label=label,
                          color=(colours or {}).get(label))
        ax.set_xlabel(title)
        ax.set_ylabel("share of samples [%]")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Training data against the evaluation flights")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def event_errors(curves: Mapping[str, Mapping[str, pd.DataFrame]], path: Path,
                 labels: Mapping[str, str], colours: Mapping[str, str | None]) -> Path:
    """One panel per event: each model's position error over the time since the event
    (median line, interquartile band over runs; frames with tau, median, q25, q75)."""
    fig, axes = plt.subplots(1, len(curves), figsize=(4.6 * len(curves), 3.5), squeeze=False,
                             constrained_layout=True, sharey=True)
    for ax, (event, models) in zip(axes[0], curves.items()):
        for model, df in models.items():
            colour = colours.get(model)
            ax.plot(df["tau"], 100 * df["median"], lw=1.3, color=colour,
                    label=labels.get(model, model))
            ax.fill_between(df["tau"], 100 * df["q25"], 100 * df["q75"], color=colour,
                            alpha=0.15, lw=0)
        ax.axvline(0.0, color="0.3", lw=0.8, ls="--")
        ax.set_yscale("log")
        ax.set_title(event)
        ax.set_xlabel("time since the event [s]")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel("position error [cm]")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Tracking error around an in-flight change of the plant (median, IQR)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def level_heatmap(table: pd.DataFrame, levels: Sequence[str], models: Sequence[str],
                  metrics: Mapping[str, str], path: Path, labels: Mapping[str, str]) -> Path:
    """One panel per metric: models x levels, each cell the median ratio to the baseline
    (log colour scale around 1; long form: level, model and one column per metric)."""
    from matplotlib.colors import LogNorm

    fig, axes = plt.subplots(1, len(metrics), figsize=(3.2 + 1.1 * len(levels) * len(metrics),
                                                       1.2 + 0.55 * len(models)),
                             squeeze=False, constrained_layout=True)
    for ax, (metric, title) in zip(axes[0], metrics.items()):
        grid = np.full((len(models), len(levels)), np.nan)
        for r in table.itertuples():
            if r.model in models and r.level in levels:
                grid[models.index(r.model), levels.index(r.level)] = getattr(r, metric)
        im = ax.imshow(grid, cmap="RdYlGn_r", norm=LogNorm(vmin=0.01, vmax=10.0),
                       aspect="auto")
        for i in range(len(models)):
            for j in range(len(levels)):
                if np.isfinite(grid[i, j]):
                    ax.text(j, i, f"{grid[i, j]:.2f}", ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(levels)), levels, rotation=30, fontsize=8)
        ax.set_yticks(range(len(models)), [labels.get(m, m) for m in models], fontsize=8)
        ax.set_title(f"{title} / nominal's", fontsize=9)
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def horizon_curves(metrics: pd.DataFrame, published: Mapping, models: Sequence[str],
                   show, path: Path) -> Path:
    """One panel per error: each model's pooled MAE against the horizon h (lines, ours; a
    long-form metrics table with traj "all" and a horizon column) and the published rows
    at their horizons (points)."""
    errors = {"position": "m", "velocity": "m/s", "rotation": "rad", "body_rate": "rad/s"}
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.6), constrained_layout=True)
    pooled = metrics[(metrics["traj"] == "all") & metrics["horizon"].notna()]
    markers = "osD^v<>"
    for ax, (error, unit) in zip(axes, errors.items()):
        for model in models:
            sel = pooled[(pooled["model"] == model) & (pooled["metric"] == f"mae_{error}")]
            sel = sel.sort_values("horizon")
            ax.plot(sel["horizon"].astype(int), sel["value"], lw=1.4, color=show.colour(model),
                    label=f"{show.label(model)} (ours)")
        hs = list(published.get("horizons", []))
        for k, (name, values) in enumerate(published.get("rows", {}).items()):
            if values.get(error):
                ax.plot(hs, values[error][:len(hs)], ls="none", marker=markers[k % 7],
                        color="0.25", mfc="none", label=f"{name} (published)")
        ax.set_yscale("log")
        ax.set_title(f"{error.replace('_', ' ')} MAE [{unit}]")
        ax.set_xlabel("horizon h [samples of 10 ms]")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    fig.suptitle("Real flights (melon test flights): multi-step prediction error against the "
                 "horizon; points: the published table, processed differently")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def lag_curves(flights: pd.DataFrame, show, path: Path) -> Path:
    """RMSE (median over cells, log scale) against the motor time constant for each model
    with the 12-state MPC (dashed) and the motor-aware MPC (solid); a diverged median is
    marked x. ``flights``: reports.motors.flights of the lag study (tau, motor, model,
    rmse, bad and the cell columns)."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    styles = {"none": ("--", "12-state"), "first_order": ("-", "motor-aware")}
    for (model, motor), g in flights.groupby(["model", "motor"]):
        ls, name = styles.get(motor, (":", motor))
        per_tau = g.groupby("tau").agg(rmse=("rmse", "median"), bad=("bad", "mean"))
        ax.plot(per_tau.index, 100 * per_tau["rmse"], ls=ls, marker="o", ms=3,
                color=show.colour(model), label=f"{name} {show.mpc_label(model)}")
        bad = per_tau[per_tau["bad"] > 0.5]
        ax.plot(bad.index, 100 * bad["rmse"], ls="none", marker="x", ms=8, color="k")
    ax.set_yscale("log")
    ax.set_xlabel("motor time constant tau_m [s] (the MPC steps every 0.05 s)")
    ax.set_ylabel("RMSE [cm], median over cells")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title("RotorPy's Crazyflie against its motor lag (x: most flights diverged)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
