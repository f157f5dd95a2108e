"""Gap analysis: the paper's headline numbers at each level of a one-factor-at-a-time
screening around the paper's protocol, and whether any level meets every claim.

Reads the two ablation studies' tables (closed loop: ``section: protocol_ablation``; open
loop: ``protocol_ablation_open_loop``); a job's level is its ``ablation=<level>`` override.
A level that only one half ran (e.g. MPC weights: closed loop) takes the other half's
numbers from the ``base`` level, where that factor has no effect. The claims are the
paper's (Sec. IV-B): both models beat nominal by over 80 % in open loop, and the point
values 19.1, 45.5, 60.2, 67.8 % within +-10 points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
import pandas as pd

from reports.headline import headlines
from reports.tables import (BAND, Display, Headline, Study, is_threshold, override_value,
                            override_values, where_override)
from reports.text import fmt

SECTION = "protocol_ablation"
OPEN_SECTION = "protocol_ablation_open_loop"
BASE = "base"
CLAIMS = ("open_gp_vs_nominal", "open_knode_vs_nominal", "open_knode_vs_gp",
          "open_knode_vs_gp_lemniscate", "closed_knode_vs_nominal", "closed_knode_vs_gp")


def level_of(job: str) -> Optional[str]:
    """The ablation level in a job's directory name (``ablation=<level>,...``)."""
    return override_value(job, "ablation")


def levels(study: Study) -> list[str]:
    """The levels a study ran, in its sweep's order."""
    return override_values(study, "ablation")


def at_level(study: Study, level: str) -> Study:
    """The study's jobs and metrics of one level."""
    return where_override(study, "ablation", level)


def shortfall(key: str, value: float, paper: float) -> float:
    """Percentage points by which a measured value misses its claim (0 when it meets it)."""
    if not np.isfinite(value):
        return float("inf")
    if is_threshold(key):
        return max(0.0, paper - value)
    return max(0.0, abs(value - paper) - BAND)


@dataclass(frozen=True)
class Level:
    """One ablation level's headline numbers for the paper's method."""

    name: str
    heads: dict  # claim key -> Headline
    borrowed: tuple = ()  # claims taken from the base level (the factor does not act there)

    def value(self, key: str) -> float:
        h = self.heads.get(key)
        return h.measured if h is not None else float("nan")

    @property
    def misses(self) -> dict:
        """claim key -> shortfall in points, for every claim."""
        return {k: shortfall(k, self.value(k), self.heads[k].paper) if k in self.heads
                else float("inf") for k in CLAIMS}

    @property
    def meets_all(self) -> bool:
        return all(v == 0.0 for v in self.misses.values())

    @property
    def worst(self) -> float:
        return max(self.misses.values())

    @property
    def total(self) -> float:
        return sum(self.misses.values())


def _paper_heads(heads: Sequence[Headline], show: Display) -> dict:
    """The headlines of the paper's method (its recipe's KNODE and its GP), by claim."""
    return {h.key: h for h in heads if show.is_paper(h.model) and h.key in CLAIMS}


def screen(open_study: Study, closed: Study, show: Display) -> list[Level]:
    """Every level's headline numbers (open-loop claims from the open study, closed-loop ones
    from the closed study; a level missing from one half borrows base's there)."""
    names = list(dict.fromkeys([*levels(open_study), *levels(closed)]))
    out = []
    for name in names:
        o = name if name in levels(open_study) else BASE
        c = name if name in levels(closed) else BASE
        heads = headlines(at_level(open_study, o), at_level(closed, c), show)
        borrowed = tuple(k for k in CLAIMS if (k.startswith("open") and o != name)
                         or (k.startswith("closed") and c != name))
        out.append(Level(name, _paper_heads(heads, show), borrowed))
    return out


def verdict(screened: Sequence[Level]) -> tuple[Optional[Level], list[Level]]:
    """(the closest level: the smallest worst miss, ties broken by the total miss; every
    level that meets all claims); None when nothing ran."""
    hits = [lv for lv in screened if lv.meets_all]
    closest = min(screened, key=lambda lv: (lv.worst, lv.total)) if screened else None
    return closest, hits


def section(open_study: Study, closed: Study, show: Display) -> list[str]:
    """Markdown: per level the six headline numbers (DTW, with intervals), their change from
    the base level, and the verdict."""
    title = "## Gap analysis: the paper's protocol, one factor at a time"
    if not closed.ran and not open_study.ran:
        return [title, "", "Not run (`make reproduce-all` runs protocol_ablation and "
                "protocol_ablation_open_loop).", ""]
    screened = screen(open_study, closed, show)
    base = next((lv for lv in screened if lv.name == BASE), None)
    some = next((h for lv in screened for h in lv.heads.values()), None)
    if base is None or some is None:
        return [title, "", "No base level or no paper-recipe model in the ablation tables.", ""]
    keys = [k for k in CLAIMS if k in base.heads]

    def name(k: str) -> str:  # a claim's short label, e.g. "KNODE vs GP (all cells) (OL)"
        return (base.heads[k].note.split(", ", 1)[-1].replace("KNODE-MPC, paper recipe",
                                                               "KNODE-MPC")
                .replace("KNODE, paper recipe", "KNODE")
                + (" (OL)" if k.startswith("open") else " (CL)"))

    design = factorial_levels(closed)
    stage2 = (f" The second stage crosses two factors: `{design[2]}` sets both `{design[0]}` "
              f"and `{design[1]}` (a 2 x 2 factorial with `base`; below the table)."
              if design else "")
    lines = [title, "", "Each level changes one factor from the screening's centre (level "
             "`base`: the paper's protocol, conf/protocol/paper.yaml, with the constant rotor "
             "drag at our starting sizes, drag=paper_constant; the levels are "
             "conf/ablation/*.yaml) "
             "on a reduced grid (both families, r 2, 4, 7 m, 0.5, 1, 1.75 m/s, 3 seeds)."
             f"{stage2} "
             "Cells: DTW improvement [%] with its 95 % CI and, in parentheses, its change "
             "from `base` in points. A number in italics comes from `base` (the factor does not act "
             "there). Claims: > 80 % for both models against nominal in open loop, the point "
             f"values within +-{BAND:g} points.", "",
             "| level | " + " | ".join(name(k) for k in keys)
             + " | claims met | worst miss [points] |",
             "|---" * (len(keys) + 3) + "|",
             "| paper | " + " | ".join(("> 80" if is_threshold(k) else f"{base.heads[k].paper:.1f}")
                                       for k in keys) + " | | |"]
    for lv in screened:
        cells = []
        for k in keys:
            h = lv.heads.get(k)
            if h is None:
                cells.append("n/a")
                continue
            text = (f"{fmt(h.measured)} [{fmt(h.dtw.lo)}, {fmt(h.dtw.hi)}]" if h.dtw.finite
                    else fmt(h.measured))
            if lv.name != BASE and k not in lv.borrowed and np.isfinite(
                    h.measured - base.value(k)):
                text += f" ({h.measured - base.value(k):+.1f})"
            cells.append(f"*{text}*" if k in lv.borrowed else text)
        met = sum(v == 0.0 for v in lv.misses.values())
        lines.append(f"| `{lv.name}` | " + " | ".join(cells) + f" | {met}/{len(CLAIMS)} | "
                     f"{fmt(lv.worst)} |")
    closest, hits = verdict(screened)
    lines.append("")
    if hits:
        lines.append("**Verdict**: the paper's recipe meets every headline claim at "
                     + ", ".join(f"`{lv.name}`" for lv in hits) + ".")
    elif closest is not None:
        far = ", ".join(f"{name(k) if k in base.heads else k} by {fmt(v)} points"
                        for k, v in closest.misses.items() if v > 0)
        lines.append(f"**Verdict**: no level meets every claim. The closest is `{closest.name}` "
                     f"(worst miss {fmt(closest.worst)} points); there it still misses {far}.")
    moves = {}
    for k in keys:
        changes = [(abs(lv.value(k) - base.value(k)), lv.name) for lv in screened
                   if lv.name not in (BASE, *design[2:]) and k not in lv.borrowed
                   and np.isfinite(lv.value(k) - base.value(k))]
        if changes:
            moves[k] = max(changes)
    if moves:
        lines += ["", "The single factor that moves each number most (points from `base`): "
                  + "; ".join(f"{name(k)}: `{level}` ({fmt(d)})"
                              for k, (d, level) in moves.items())
                  + "."]
    effects = factorial_effects(screened, design) if design else {}
    if effects:
        a, b, ab = design
        lines += ["", f"Second stage, 2 x 2 factorial (`base`, `{a}`, `{b}`, `{ab}`): main "
                  "effects (the mean of a factor's two changes, one at each level of the "
                  "other) and the interaction ((ab - a) - (b - base)), in points of each "
                  "headline number:", "",
                  f"| claim | effect of `{a}` | effect of `{b}` | interaction |",
                  "|---|---|---|---|"]
        lines += [f"| {name(k)} | {e[0]:+.1f} | {e[1]:+.1f} | {e[2]:+.1f} |"
                  for k, e in effects.items() if k in keys]
    return lines + [""]


def factorial_levels(closed: Study) -> tuple:
    """The second stage's levels (a, b, ab) from the study's metadata (``meta.factorial``:
    the level changing factor A, the one changing B, the one changing both), when every one
    of them ran; () otherwise."""
    given = closed.meta.get("factorial") if closed.ran else None  # a list (from parquet: an array)
    names = tuple(str(v) for v in (given if given is not None else ()))
    return names if len(names) == 3 and set(names) <= set(levels(closed)) else ()


def factorial_effects(screened: Sequence[Level], design: Sequence[str]) -> dict:
    """claim -> (main effect of A, main effect of B, interaction) in points, from the four
    corners base, a, b, ab of a 2 x 2 design (claims every corner has)."""
    by = {lv.name: lv for lv in screened}
    if not design or any(n not in by for n in (BASE, *design)):
        return {}
    y0, ya, yb, yab = (by[n] for n in (BASE, *design))
    out = {}
    for k in CLAIMS:
        v = [lv.value(k) for lv in (y0, ya, yb, yab)]
        if all(np.isfinite(v)) and not any(k in lv.borrowed for lv in (ya, yb, yab)):
            out[k] = (((v[1] - v[0]) + (v[3] - v[2])) / 2, ((v[2] - v[0]) + (v[3] - v[1])) / 2,
                      (v[3] - v[1]) - (v[2] - v[0]))
    return out
