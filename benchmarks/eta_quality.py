"""How good the pipeline's ETA was, from its log (a run without a terminal).

    make reproduce-paper 2>&1 | tee paper.log
    python -m benchmarks.eta_quality paper.log

Reads the ``[progress] <study>: n/N jobs ..., elapsed M:SS, ETA M:SS`` lines
(records.progress) and, per study that ran over 60 s, compares each ETA logged from 25 %
of its jobs on (before the last) with the true time left (the study's final elapsed
time minus the line's). Target: within +-30 % in at least 80 % of those samples, for
every such study; a study with no such sample is reported, not scored.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

LINE = re.compile(r"\[progress\] (?P<study>\S+): (?P<done>\d+)/(?P<total>\d+) jobs .*?"
                  r"elapsed (?P<elapsed>[\d:]+), ETA (?P<eta>[\d:?]+)")
MIN_STUDY_S = 60.0  # s: studies shorter than this are not scored
FROM_SHARE = 0.25  # of a study's jobs done: samples from here on are scored
TOLERANCE = 0.30  # relative error of the ETA against the true time left
REQUIRED = 0.80  # share of scored samples within the tolerance


def seconds(text: str) -> float:
    """'h:mm:ss' or 'm:ss' as seconds (nan for '?')."""
    if "?" in text:
        return float("nan")
    value = 0.0
    for part in text.split(":"):
        value = 60 * value + int(part)
    return value


def samples(lines) -> dict[str, list[tuple[int, int, float, float]]]:
    """Per study, its (done, total, elapsed s, eta s) lines in order."""
    out: dict[str, list] = {}
    for line in lines:
        m = LINE.search(line)
        if m:
            out.setdefault(m["study"], []).append(
                (int(m["done"]), int(m["total"]), seconds(m["elapsed"]), seconds(m["eta"])))
    return out


def score(rows: list[tuple[int, int, float, float]]) -> tuple[float, int, int]:
    """(the study's wall time s, samples scored, samples within the tolerance)."""
    end = rows[-1][2]
    scored = within = 0
    for done, total, elapsed, eta in rows[:-1]:
        left = end - elapsed
        if total == 0 or done / total < FROM_SHARE or done >= total or left <= 0 or eta != eta:
            continue
        scored += 1
        within += abs(eta - left) <= TOLERANCE * left
    return end, scored, within


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log", type=Path)
    args = parser.parse_args(argv)
    found = samples(args.log.read_text(errors="replace").splitlines())
    if not found:
        print(f"error: log={args.log} is invalid; allowed: a pipeline log with [progress] lines")
        return 2
    ok = True
    print(f"{'study':28s} {'wall':>7s} {'lines':>6s} {'scored':>6s} {'within 30 %':>12s}  verdict")
    for study, rows in found.items():
        end, scored, within = score(rows)
        if end < MIN_STUDY_S:
            verdict = "not scored (< 60 s)"
        elif scored == 0:
            verdict = "no sample from 25 % on"
        else:
            passed = within / scored >= REQUIRED
            ok &= passed
            verdict = "PASS" if passed else "FAIL"
        share = f"{100 * within / scored:.0f} %" if scored else "-"
        print(f"{study:28s} {end:6.0f}s {len(rows):6d} {scored:6d} {share:>12s}  {verdict}")
    print(f"ETA within +-30 % in >= 80 % of the samples from 25 % on, every study over 60 s: "
          f"{'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
