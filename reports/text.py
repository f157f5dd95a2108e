"""Report text: markdown rows for the headline and Table I, and the known differences."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from reports.stats import Estimate
from reports.tables import (BAND, FRACTIONS, PAPER_TABLE1, Headline, Study, error_split,
                            is_threshold)

# Facts about this suite's setup that bear on a number that differs from the paper's. A
# measured number is never typed here: a {placeholder} is filled from the tables (facts()).
DIFFERENCES = {
    "open_gp_vs_nominal": (
        "The GP follows the paper's specification: ConstantKernel x RBF (one length scale, "
        "scikit-learn's RBF(); `model.ard=true` for one per input) on all 16 of [x, u] "
        "(positions included), fitted to 80 points of the paper's two 8 s circles at 1 m/s. "
        "Its 8 s training circles sweep only {gp_heading_span} of headings each (measured "
        "on the recorded flights: training/coverage.py), so along most of a 20 s test "
        "flight, and at other radii and speeds, the inputs are far from all 80 points in the "
        "RBF metric (fitted length scale {gp_length_scale} in inputs normalised to unit std). "
        "There the kernel terms vanish and, with `normalize_y=True`, the correction tends to "
        "the GP's prior mean, the mean training residual ({gp_prior_mean} m/s^2; the labels' "
        "std is {gp_label_std} m/s^2): a constant correction fitted on two arcs, applied "
        "everywhere, not the nominal model (the by-speed table below). The paper's GP "
        "generalised better; its fitted length scales are not reported. Errors here are DTW "
        "over 1 s windows re-initialised from the true state (docs/findings.md, 'Open-loop "
        "protocol'); the paper does not give its window."),
    "open_knode_vs_nominal": (
        "`model=knode` is a velocity-only residual trained on the data spec its YAML names "
        "(the variants table says which and how it differs; docs/findings.md, 'What "
        "generalises'); the paper's own recipe (`model=knode_paper`) is in the 'paper recipe' "
        "rows."),
    "open_knode_vs_gp": (
        "`model=knode` trains on its own data spec (the variants table), whose flights sweep "
        "{knode_heading_span} of headings each, the GP on the paper's two circles "
        "({gp_heading_span}); the "
        "measured margin is {direction} the paper's. This compares the two recipes "
        "(features and data) as much as the two model classes."),
    "open_knode_vs_gp_lemniscate": (
        "As above: lemniscates visit headings and accelerations that the paper's 8 s "
        "circles do not."),
    "closed_knode_vs_nominal": (
        "The grids' simulated plant: {plant_drag}. Nominal MPC's RMSE at 1 m/s is "
        "{nominal_rmse_1ms} across the grid's cells ({nominal_split_1ms}). `model=knode`'s "
        "training flights sweep {knode_heading_span} of headings each (the paper's "
        "circles: {gp_heading_span}), so its correction is fitted along "
        "the whole of a test flight's heading range; the measured improvement is {direction} "
        "the paper's."),
    "closed_knode_vs_gp": (
        "GP-MPC uses the paper's GP (see the open-loop notes), whose correction off its "
        "training arcs tends to a constant (Fig. 4 and the by-speed table show it cell by "
        "cell); the measured margin of KNODE-MPC over GP-MPC is {direction} the paper's."),
    "table1": (
        "`model.data_fraction=f` trains on a fraction f of every training flight; the paper "
        "does not say how its fractions were drawn or trained. `model.subsample` draws it: "
        "`strided` (every 1/f-th one-step pair over the whole flight, so the one-step time "
        "step stays the recorded 2 ms), `random` (seeded, also pairs) or `prefix` (the first "
        "fraction of each flight; the take-off ramp from hover, until the speed first reaches "
        "{cruise_share} of the commanded one, is the first {paper_ramp_share} of each of the paper's "
        "8 s training flights, so a prefix of f <= 1/4 is mostly ramp). `model.budget` trains it for the full data's epochs "
        "(`epochs`: fewer gradient steps on less data) or its gradient steps (`steps`: data "
        "size alone changes). The table above is the paper's recipe with strided pairs and "
        "fixed epochs, the closest reading of the paper: its training time grows with f "
        "({paper_train_s}), as a fixed number of epochs does and equal gradient steps "
        "would not. The other protocols are in the table below when `make reproduce-all` "
        "ran them."),
    "train_s": (
        "the paper reports {paper_train_s} (its hardware and epoch count are not given); here "
        "the paper's KNODE recipe trains a fixed 200 epochs (minibatches of 500) on one core "
        "of a 2-core CPU (two jobs in parallel), so the time is seconds and grows with the "
        "number of samples, as in the paper."),
}


# How the report names a drag setting's rotor term (the keys of physics.params.DragParams).
DRAG_FORMS = {"constant": ("the paper's constant body-frame rotor drag D_rotor^B = "
                           "[C_D,rotor, C_D,rotor, 0], C_D,rotor = {rotor_cd:g} m/s^2"),
              "linear": ("a velocity-proportional rotor drag (ours), "
                         "k_rotor = {rotor_k:g} kg/s")}


def drag_text(protocol: str, choice: str, params: str) -> str:
    """'`protocol=paper`, `drag=paper_closest`: <rotor term>, and quadratic fuselage drag
    with C_D = ... kg/m', from a job's recorded protocol (none: the drag was chosen
    directly), drag choice and sizes (JSON)."""
    try:
        sizes = json.loads(params) if params else {}
    except ValueError:
        sizes = {}
    form = str(sizes.get("rotor_form", ""))
    try:
        rotor = DRAG_FORMS[form].format(**sizes)
    except (KeyError, ValueError):
        rotor = f"rotor drag form {form or 'not recorded'} ({params or 'no sizes'})"
    fuselage = (f", and quadratic fuselage drag with C_D = {sizes['fuselage_cd']:g} kg/m"
                if "fuselage_cd" in sizes else "")
    head = (f"`protocol={protocol}`, " if protocol else "") + f"`drag={choice or 'not recorded'}`"
    return f"{head}: {rotor}{fuselage}"


def plant_drag(*studies: Study) -> str:
    """The simulated drag the studies' ok jobs flew, one text per distinct setting."""
    seen = []
    for st in studies:
        jobs = st.jobs
        if not st.ran or "drag_params" not in jobs:
            continue
        ok = jobs[(jobs["status"] == "ok") & jobs["drag_params"].fillna("").astype(bool)]
        for row in ok[["protocol", "drag", "drag_params"]].drop_duplicates().itertuples():
            seen.append(drag_text(str(row.protocol or ""), str(row.drag or ""),
                                  str(row.drag_params)))
    seen = list(dict.fromkeys(seen))
    return "; ".join(seen) if seen else "not recorded (tables from before the jobs kept it)"


def fmt(v: float, digits: int = 1) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.{digits}f}"


def _verdict(key: str, measured: float, paper: float) -> str:
    if not np.isfinite(measured):
        return "no value"
    if is_threshold(key):  # the paper: "over 80 %"
        return "meets > 80 %" if measured > paper else "below 80 %"
    return "within 10 points" if abs(measured - paper) <= BAND else (
        "higher" if measured > paper else "lower")


def _estimate(e: Estimate) -> str:
    return f"{fmt(e.value)} % [{fmt(e.lo)}, {fmt(e.hi)}]" if e.finite else "n/a"


HEADLINE_HEAD = ["| quantity | paper | DTW: measured [95 % CI] | P(better) | "
                 "RMSE: measured [95 % CI] | DTW, each seed alone | cells | verdict |",
                 "|---|---|---|---|---|---|---|---|"]


def headline_rows(heads: list[Headline]) -> list[str]:
    """One row per headline: the paper's number, the DTW improvement with its interval and
    probability of improvement, the RMSE improvement beside it, the verdict (on DTW, the
    paper's metric; where RMSE gives another verdict, the row says so)."""
    rows = list(HEADLINE_HEAD)
    for h in heads:
        cells = f"{h.cells}/{h.expected}" + ("" if h.complete else " (incomplete)")
        paper = "> 80" if is_threshold(h.key) else f"{h.paper:.1f}"
        verdict = _verdict(h.key, h.measured, h.paper)
        by_rmse = _verdict(h.key, h.rmse.value, h.paper)
        if h.rmse.finite and by_rmse != verdict:
            verdict += f"; **RMSE disagrees: {by_rmse}**"
        seeds = ", ".join(fmt(v) for v in h.per_seed) or "one seed"
        p_better = fmt(h.dtw.p_better, 2) if h.dtw.finite else "n/a"
        dtw = (f"{fmt(h.measured)} % [{fmt(h.dtw.lo)}, {fmt(h.dtw.hi)}]" if h.dtw.finite
               else f"{fmt(h.measured)} %")
        rows.append(f"| {h.note} | {paper} % | {dtw} | {p_better} | {_estimate(h.rmse)} "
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


def _train_values(train: Study | None, metric: str, model: str | None = None) -> pd.Series:
    """A train_models metric's values (every seed; of ``model``'s runs only when given)."""
    m = train.metrics if train is not None and train.ran else pd.DataFrame()
    if not len(m):
        return pd.Series(dtype=float)
    sel = m[m["metric"] == metric]
    return (sel[sel["model"] == model] if model is not None else sel)["value"]


def _train_fact(train: Study | None, metric: str, digits: int = 3) -> str:
    """The median over seeds of a train_models metric, or 'not measured'."""
    sel = _train_values(train, metric)
    return f"{sel.median():.{digits}g}" if len(sel) else "not measured"


def _span(train: Study | None, model: str) -> str:
    """'lo-hi deg': the heading ranges that model's training flights sweep."""
    lo = _train_values(train, "data_heading_span_min_deg", model)
    hi = _train_values(train, "data_heading_span_max_deg", model)
    return f"{lo.min():.0f}-{hi.max():.0f} deg" if len(lo) and len(hi) else "(not measured) deg"


def _coverage_facts(train: Study | None, gp: str = "gp", paper_knode: str = "knode_paper",
                    knode: str = "knode") -> dict[str, str]:
    """The heading ranges the GP's and ``knode``'s training flights sweep, and the take-off
    ramp's share of the paper recipe's training flights (training.coverage, recorded by
    the train task)."""
    ramp = _train_values(train, "data_ramp_share_max", paper_knode)
    cruise = _train_values(train, "data_cruise_share", paper_knode)
    return {"gp_heading_span": _span(train, gp), "knode_heading_span": _span(train, knode),
            "paper_ramp_share": f"{100 * ramp.max():.0f} %" if len(ramp) else "(not measured)",
            "cruise_share": f"{100 * cruise.max():.0f} %" if len(cruise) else "(not measured)"}


def facts(closed: Study, baseline: str = "nominal",
          train: Study | None = None, opened: Study | None = None) -> dict[str, str]:
    """The numbers the explanations quote, computed from the tables."""
    rmse = closed.metrics
    sel = (rmse[(rmse["metric"] == "rmse") & (rmse["model"] == baseline)
                & np.isclose(rmse["speed"].astype(float), 1.0)] if len(rmse) else rmse)
    span = (f"{100 * sel['value'].min():.1f}-{100 * sel['value'].max():.1f} cm" if len(sel)
            else "not measured")
    paper = PAPER_TABLE1["train_s"]
    grids = (closed,) if opened is None else (opened, closed)
    split = error_split(closed)
    split = split[(split["model"] == baseline) & np.isclose(split["speed"].astype(float), 1.0)]
    parts = (f"median along-track {split['rmse_along'].iloc[0]:.1f} cm, cross-track "
             f"{split['rmse_cross'].iloc[0]:.1f} cm" if len(split)
             else "its along-/cross-track split not measured")
    return {"nominal_rmse_1ms": span, "paper_train_s": f"{min(paper):.0f}-{max(paper):.0f} s",
            "plant_drag": plant_drag(*grids), "nominal_split_1ms": parts,
            **_coverage_facts(train),
            **{k: _train_fact(train, k) for k in ("gp_length_scale", "gp_prior_mean",
                                                  "gp_label_std")}}


INTRO = ("Improvement = 100 (1 - median A / median B) %, medians over grid cells, each cell "
         "the median over seeds of A's error / nominal's in that cell; DTW is the paper's "
         "metric, RMSE the time-aligned error (DTW warps along-track lag away). 95 % CI: "
         "two-stage bootstrap, cells drawn with replacement and, inside each, the seeds "
         "(reports/stats.py). P(better): the probability that a run of A has a lower DTW than "
         "one of B (or than nominal) in a random cell. The verdict is on DTW, as the paper's.")


def headline_section(heads: list[Headline], show, plant: str = "") -> list[str]:
    """'Paper vs measured': the paper's method (``recipe: paper``) first, then our
    variants, each variant named with how it differs from the paper's recipe; ``plant``:
    the simulated plant the grids flew (plant_drag)."""
    paper = [h for h in heads if show.is_paper(h.model)]
    variants = [h for h in heads if not show.is_paper(h.model)]
    lines = ["## Paper vs measured", "", INTRO, ""]
    if plant:
        lines += [f"Simulated plant of these grids: {plant}.", ""]
    lines += ["### The paper's method: its KNODE recipe and its GP", ""]
    lines += headline_rows(paper) if paper else ["No model of the grids is marked as the "
                                                 "paper's recipe (display.recipe: paper)."]
    if variants:
        lines += ["", "### Our variants, beside the paper's method", ""]
        lines += headline_rows(variants)
        lines += [""] + [f"- **{show.label(m)}** (`model={m}`) differs from the paper's recipe:"
                         f" {show.differs.get(m) or 'not stated (display.differs)'}."
                         for m in dict.fromkeys(h.model for h in variants)]
    return lines


def differences(heads: list[Headline], show, known: dict, note, primary: str) -> list[str]:
    """'Where we differ, and why': for the GP's open-loop row and the primary variant's rows
    that miss the paper's number, the setup facts that bear on it (numbers from ``known``,
    computed from the tables; the texts describe ``primary``); then the paper recipe's own
    note (``note(model)``)."""
    lines = ["", "## Where we differ, and why", ""]
    for h in heads:
        off = not np.isfinite(h.measured) or _verdict(h.key, h.measured, h.paper) not in (
            "meets > 80 %", "within 10 points")
        gp_row = h.key == "open_gp_vs_nominal"
        if off and (gp_row or h.model == primary) and h.key in DIFFERENCES:
            direction = ("above" if np.isfinite(h.measured) and h.measured > h.paper
                         else "below")
            lines.append(f"- **{h.note}**: paper {h.paper:.1f} %, measured {fmt(h.measured)} %. "
                         f"{DIFFERENCES[h.key].format(direction=direction, **known)}")
    for model in dict.fromkeys(h.model for h in heads if show.is_paper(h.model)):
        text = note(model)
        if text:
            lines.append(f"- **{show.label(model)}** (`model={model}`): {text}")
    return lines


DRAWS = {"strided": "every 1/f-th pair", "random": "random pairs (seeded)",
         "prefix": "first fraction of each flight", "": "first fraction of each flight"}
BUDGETS = {"epochs": "same epochs", "steps": "same gradient steps", "": "same epochs"}


def table1_protocol_rows(tables: list[tuple[str, tuple[str, str, str], pd.DataFrame]],
                         label) -> list[str]:
    """Table I under every protocol the sample-complexity studies ran: one row per (study,
    model, draw, budget) and radius, DTW / nominal MPC's [%] (median over seeds), the paper's
    first; ``label(model)``: the model's report label."""
    head = ("| model | draw of the fraction f | budget | radius | "
            + " | ".join(f"1/{int(round(1 / f))}" if f < 1 else "1" for f in FRACTIONS)
            + " | training time [s], 1/16 to 1 | study |")
    rows = [head, "|---" * (len(FRACTIONS) + 6) + "|"]
    for key in ("r3", "r4"):
        rows.append(f"| paper | not stated | not stated | {key[1]} m | "
                    + " | ".join(f"{v:.1f}" for v in PAPER_TABLE1[key]) + " | "
                    + f"{PAPER_TABLE1['train_s'][0]:.0f} to {PAPER_TABLE1['train_s'][-1]:.0f} | |")
    for study, (model, draw, budget), t1 in tables:
        for key in ("r3", "r4"):
            cells = [fmt(v) if np.isfinite(v) else "no run" for v in t1[key]]
            times = t1["train_s"].to_numpy(float)
            rows.append(f"| {label(model)} | {DRAWS.get(draw, draw)} | {BUDGETS.get(budget, budget)}"
                        f" | {key[1]} m | " + " | ".join(cells)
                        + f" | {fmt(times[0])} to {fmt(times[-1])} | {study} |")
    return rows
