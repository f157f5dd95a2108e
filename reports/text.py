"""Report text: markdown rows for the headline and Table I, and the known differences."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.tables import FRACTIONS, PAPER_TABLE1, Headline, Study

# Facts about this suite's setup that bear on a number that differs from the paper's. A
# measured number is never typed here: a {placeholder} is filled from the tables (facts()).
DIFFERENCES = {
    "open_gp_vs_nominal": (
        "The GP follows the paper's specification: ConstantKernel x RBF (one length scale, "
        "scikit-learn's RBF(); `model.ard=true` for one per input) on all 16 of [x, u] "
        "(positions included), fitted to 80 points of the paper's two 8 s circles at 1 m/s. Each 8 s circle sweeps only 67-134 deg of headings, so along most of a "
        "20 s test flight, and at other radii and speeds, the inputs are far from all 80 "
        "points in the RBF metric and the GP's correction fades towards its prior mean, "
        "i.e. the nominal model (the by-speed table below). The paper's GP generalised "
        "better; its fitted length scales are not reported. Errors here are DTW over 1 s "
        "windows re-initialised from the true state (docs/findings.md, 'Open-loop protocol'); the "
        "paper does not give its window."),
    "open_knode_vs_nominal": (
        "`model=knode` is a velocity-only residual trained on the paper's circles plus two "
        "full laps (`data=extended`, docs/findings.md, 'What generalises'); the paper's own recipe "
        "(`model=knode_paper`) is in the 'paper recipe' rows."),
    "open_knode_vs_gp": (
        "Follows from the GP row: the GP corrects little away from its training arcs, while "
        "`model=knode` sees every heading in training (`data=extended`), so KNODE's margin "
        "is far larger than the paper's. This compares the two papers' recipes (features "
        "and data) as much as the two model classes."),
    "open_knode_vs_gp_lemniscate": (
        "As above: lemniscates visit headings and accelerations that the paper's 8 s "
        "circles do not."),
    "closed_knode_vs_nominal": (
        "Our drag is a Crazyflie-like linear rotor drag plus quadratic fuselage drag "
        "(docs/findings.md, 'Drag model'); nominal MPC's error is mostly the steady lag that "
        "drag causes (its RMSE at 1 m/s: {nominal_rmse_1ms} across the grid's cells), which a "
        "residual that has seen every heading removes almost entirely, so the improvement "
        "exceeds the paper's."),
    "closed_knode_vs_gp": (
        "GP-MPC uses the paper's GP (see the open-loop notes); in closed loop over 20 s "
        "flights it is near, or worse than, nominal MPC in most cells (Fig. 4 and the "
        "by-speed table), which makes KNODE-MPC's margin over GP-MPC larger than the "
        "paper's."),
    "table1": (
        "`model.data_fraction=f` trains on the first fraction f of every training flight "
        "(the paper does not say how its fractions were drawn). Each flight starts with a "
        "2 s smooth ramp from hover, so fractions up to 1/4 of the 8 s flights hold little "
        "but the ramp at low speed, and the model they give corrects the cruise poorly or "
        "wrongly (>= 100 % is no better than nominal MPC); the full data set, with its two "
        "heading-covering laps, gives far lower errors than the paper's."),
    "train_s": (
        "the paper reports {paper_train_s} (its hardware and epoch count are not given); here "
        "KNODE trains a fixed 100 epochs (minibatches of 1000) on one core of a 2-core CPU "
        "(two jobs in parallel), so the time is seconds and grows with the number of "
        "samples, as in the paper."),
}


def fmt(v: float, digits: int = 1) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.{digits}f}"


def headline_rows(heads: list[Headline]) -> list[str]:
    rows = ["| quantity | paper | measured: median [IQR] | each seed alone | cells | |",
            "|---|---|---|---|---|---|"]
    for h in heads:
        cells = f"{h.cells}/{h.expected}" + ("" if h.complete else " (incomplete)")
        if h.key.endswith("vs_nominal") and h.key.startswith("open"):
            # the paper's claim is "over 80 %"
            verdict = "meets > 80 %" if h.measured > 80 else "below 80 %"
            paper = "> 80"
        else:
            verdict = "within 10 points" if abs(h.measured - h.paper) <= 10 else (
                "higher" if h.measured > h.paper else "lower")
            paper = f"{h.paper:.1f}"
        seeds = ", ".join(fmt(v) for v in h.per_seed) or "one seed"
        rows.append(f"| {h.note} | {paper} % | {fmt(h.measured)} % [{fmt(h.q25)}, {fmt(h.q75)}] "
                    f"| {seeds} | {cells} | {verdict} |")
    return rows


def table1_rows(t1: pd.DataFrame) -> list[str]:
    head = "| | " + " | ".join(f"1/{int(round(1 / f))}" if f < 1 else "1" for f in FRACTIONS)
    rows = [head + " |", "|---" * (len(FRACTIONS) + 1) + "|"]
    for key, label in (("r3", "radius 3 m"), ("r4", "radius 4 m")):
        cells = []
        for row in t1.itertuples():
            v = getattr(row, key)
            if np.isfinite(v):
                cells.append(f"{v:.1f} [{getattr(row, key + '_q25'):.1f}, "
                             f"{getattr(row, key + '_q75'):.1f}]")
            else:
                cells.append(f"no run ({getattr(row, key + '_status')})")
        rows.append(f"| DTW [%], {label}, measured | " + " | ".join(cells) + " |")
        rows.append(f"| DTW [%], {label}, paper | "
                    + " | ".join(f"{v:.1f}" for v in PAPER_TABLE1[key]) + " |")
    rows.append("| training time [s], measured | "
                + " | ".join(fmt(v) for v in t1["train_s"]) + " |")
    rows.append("| training time [s], paper | "
                + " | ".join(f"{v:.0f}" for v in PAPER_TABLE1["train_s"]) + " |")
    return rows


def facts(closed: Study, baseline: str = "nominal") -> dict[str, str]:
    """The numbers the explanations quote, computed from the tables."""
    rmse = closed.metrics
    sel = (rmse[(rmse["metric"] == "rmse") & (rmse["model"] == baseline)
                & np.isclose(rmse["speed"].astype(float), 1.0)] if len(rmse) else rmse)
    span = (f"{100 * sel['value'].min():.1f}-{100 * sel['value'].max():.1f} cm" if len(sel)
            else "not measured")
    paper = PAPER_TABLE1["train_s"]
    return {"nominal_rmse_1ms": span, "paper_train_s": f"{min(paper):.0f}-{max(paper):.0f} s"}
