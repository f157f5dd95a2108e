"""The paper's headline improvements (Sec. IV-B) from the open- and closed-loop grids.

Every improvement is computed twice: in DTW (the paper's metric) and in time-aligned RMSE
(DTW warps along-track lag away), each with its bootstrap interval (``reports.stats``). The
paper's method (the models whose display block says ``recipe: paper``) comes first; every
other learned model is one of our variants and is reported in its own rows.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional

import pandas as pd

from reports.tables import Display, Headline, Study, cell_values, grid_cells, nominal_dtw
from reports.tables import improvement as _improvement

METRICS = ("dtw_3d", "rmse")  # the paper's metric, then the time-aligned one


def baseline(study: Study) -> str:
    return str(study.meta.get("baseline") or "nominal")


def learned(study: Study) -> list[str]:
    """The study's models other than its baseline, in the sweep's order."""
    return [m for m in study.models() if m != baseline(study)]


def learned_cells(study: Study, normalise: bool, seed: Optional[int] = None,
                  metric: str = "dtw_3d") -> dict[str, pd.DataFrame]:
    """Per learned model, its cell values of ``metric`` over nominal's (closed loop:
    ``normalise``, divided by nominal's flight in the same cell); {} when the study has
    no ``metric`` (tables of an older run without RMSE)."""
    names = set(study.metrics["metric"]) if len(study.metrics) else set()
    if metric != "dtw_3d" and not {metric, f"{metric}_vs_nominal"} & names:
        return {}
    cells = grid_cells(study)
    norm = nominal_dtw(study, baseline(study), metric) if normalise else None
    return {m: cell_values(study, m, cells, norm, seed, metric) for m in learned(study)}


def methods(study: Study, present, show: Display) -> list[str]:
    """The models whose improvements the headline shows: every learned model but the
    rival; the paper's method first, then the study's primary model, then the rest."""
    rival, primary = study.meta.get("rival"), study.meta.get("primary")
    ms = [m for m in learned(study) if m != rival and m in present]
    return sorted(ms, key=lambda m: (not show.is_paper(m), m != primary))


def _improvements(ol: Optional[dict], cl: Optional[dict], ol_study: Study, cl_study: Study,
                  show: Display, interval: bool = True) -> list[Headline]:
    """The paper's headlines for every learned model; ``ol``/``cl``: metric -> cells;
    ``interval``: with bootstrap intervals."""
    out: list[Headline] = []

    def improvement(*args, **kw) -> Headline:
        return _improvement(*args, **kw, interval=interval)

    rival = ol_study.meta.get("rival", "gp")
    if ol is not None and rival in ol["dtw_3d"] and methods(ol_study, ol["dtw_3d"], show):
        d, r = ol["dtw_3d"], ol.get("rmse") or {}
        lem = {k: {m: df[df["traj"] == "lemniscate"] for m, df in v.items()}
               for k, v in ol.items()}
        ld, lr = lem["dtw_3d"], lem.get("rmse") or {}
        base = show.label(baseline(ol_study))
        out.append(improvement(d[rival], None, "open_gp_vs_nominal",
                               f"open loop, {show.label(rival)} vs {base}", rival,
                               r.get(rival)))
        for m in methods(ol_study, d, show):
            name, gp = show.label(m), show.label(rival)
            out += [improvement(d[m], None, "open_knode_vs_nominal",
                                f"open loop, {name} vs {base}", m, r.get(m)),
                    improvement(d[m], d[rival], "open_knode_vs_gp",
                                f"open loop, {name} vs {gp} (all cells)", m, r.get(m),
                                r.get(rival)),
                    improvement(ld[m], ld[rival], "open_knode_vs_gp_lemniscate",
                                f"open loop, {name} vs {gp} (lemniscates)", m, lr.get(m),
                                lr.get(rival))]
    rival = cl_study.meta.get("rival", "gp")
    if cl is not None and rival in cl["dtw_3d"] and methods(cl_study, cl["dtw_3d"], show):
        d, r = cl["dtw_3d"], cl.get("rmse") or {}
        base = show.mpc_label(baseline(cl_study))
        for m in methods(cl_study, d, show):
            name, gp = show.mpc_label(m), show.mpc_label(rival)
            out += [improvement(d[m], None, "closed_knode_vs_nominal",
                                f"closed loop, {name} vs {base}", m, r.get(m)),
                    improvement(d[m], d[rival], "closed_knode_vs_gp",
                                f"closed loop, {name} vs {gp}", m, r.get(m), r.get(rival))]
    return out


def _seeds(study: Study) -> list[int]:
    """The study's seeds when it has several (per-seed values are shown then), else []."""
    seeds = sorted({int(s) for s in study.jobs["seed"].dropna()}) if study.ran else []
    return seeds if len(seeds) > 1 else []


def headlines(open_loop: Study, closed: Study, show: Display) -> list[Headline]:
    """The paper's headline improvements over all seeds (DTW and RMSE, with intervals), with
    each seed's own DTW value."""
    ol = {k: learned_cells(open_loop, False, None, k) for k in METRICS} \
        if open_loop.ran else None
    cl = {k: learned_cells(closed, True, None, k) for k in METRICS} if closed.ran else None
    heads = _improvements(ol, cl, open_loop, closed, show)
    per_seed: dict[str, list[float]] = {h.note: [] for h in heads}
    for seed in _seeds(open_loop):
        for h in _improvements({"dtw_3d": learned_cells(open_loop, False, seed)}, None,
                               open_loop, closed, show, interval=False):
            per_seed[h.note].append(h.measured)
    for seed in _seeds(closed):
        for h in _improvements(None, {"dtw_3d": learned_cells(closed, True, seed)}, open_loop,
                               closed, show, interval=False):
            per_seed[h.note].append(h.measured)
    return [replace(h, per_seed=tuple(per_seed[h.note])) for h in heads]
