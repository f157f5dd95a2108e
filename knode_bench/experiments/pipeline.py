"""The study pipeline behind ``make reproduce-paper / reproduce-all / reproduce-quick``.

Finds every study from its own ``conf/experiment/<study>.yaml`` metadata (``meta``: scope,
order, task, quick overrides) and runs each as its Hydra multirun, in order, with progress
and a closing summary. ``--lanes N`` runs N studies at a time (default 1; with
``--quick``, ``lanes`` of ``conf/quick.yaml``), each lane a
long-lived process that runs study after study in itself (so what it has imported, compiled
and loaded carries over; ``--isolated``: a process per study) with the cores shared out
among the lanes (joblib workers per lane = cores // N). A study waits for nothing but the
model cache: a model another lane is training is waited for (its lock), never trained
twice, so the tables do not depend on the lanes (tested). A study
whose every job is done for the same sources (the skipping sweeper's check) is not
launched at all. Writes ``<root>/pipeline.parquet`` (study, scope, status, seconds) for the
report's timing table. A study is added by its YAML alone. ``--quick`` runs each study's
tiny grid under the overrides of ``conf/quick.yaml`` (a small training budget) and then
the study's own ``meta.quick``.

    python -m knode_bench.experiments.pipeline --scope paper --root outputs/studies
    python -m knode_bench.experiments.pipeline --scope all --quick --root outputs/quick
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import multiprocessing
import os
import runpy
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import pandas as pd
from hydra.core.plugins import Plugins
from omegaconf import OmegaConf

from knode_bench.config import CONF_DIR
from knode_bench.config.sweep import grid_jobs
from knode_bench.experiments.lanes import lane_environment, lane_init, lane_workers
from knode_bench.records.progress import StudyProgress, summary_table, watch_study
from knode_bench.records.tables import write_parquet

SCOPES = ("paper", "beyond")


@dataclass(frozen=True)
class StudySpec:
    """A study as its experiment YAML declares it (``meta`` block)."""

    name: str
    task: str
    scope: str
    order: int
    title: str
    quick: tuple[str, ...] = ()
    requires: Optional[dict] = None  # data the study reads from a path (meta.requires)

    def missing(self) -> Optional[str]:
        """Why the study cannot run here (its data is absent), or None. ``requires``: env
        (the variable naming the directory), default (the directory without it), file
        (what must exist inside), what (the data), how (to get it), in words."""
        req = self.requires or {}
        root = Path(os.environ.get(str(req.get("env", ""))) or str(req.get("default", ".")))
        if not req or (root / str(req["file"])).exists():
            return None
        return f"{req.get('what', 'its data')} not found at {root} ({req.get('how', '')})"


def discover(conf_dir: Path = CONF_DIR) -> list[StudySpec]:
    """Every conf/experiment/*.yaml with a ``meta`` block, in (order, name) order."""
    out = []
    for path in sorted((conf_dir / "experiment").glob("*.yaml")):
        meta = OmegaConf.load(path).get("meta")
        if meta is None:
            continue
        if meta.get("scope") not in SCOPES or not meta.get("task"):
            raise ValueError(f"{path}: meta.scope={meta.get('scope')} / meta.task="
                             f"{meta.get('task')} is invalid; allowed: scope one of "
                             f"{', '.join(SCOPES)} and a task name (tasks/<task>.py)")
        out.append(StudySpec(path.stem, str(meta.task), str(meta.scope),
                             int(meta.get("order", 1000)), str(meta.get("title", path.stem)),
                             tuple(str(q) for q in meta.get("quick") or ()),
                             OmegaConf.to_container(meta.requires) if meta.get("requires")
                             else None))
    return sorted(out, key=lambda s: (s.order, s.name))


def quick_overrides(conf_dir: Path = CONF_DIR) -> tuple[str, ...]:
    """The overrides every study's quick grid shares (``conf/quick.yaml``: ``overrides``)."""
    path = conf_dir / "quick.yaml"
    items = OmegaConf.load(path).get("overrides") if path.exists() else None
    return tuple(str(item) for item in items or ())


def quick_lanes(conf_dir: Path = CONF_DIR) -> int:
    """Studies run at a time under ``--quick`` (``conf/quick.yaml``: ``lanes``, default 1).
    Tiny grids leave cores idle (a few long jobs, preflights in one process), so side by
    side they finish sooner; a full grid keeps every core busy and its last studies would
    run on a lane's share of them (measured: docs/design.md, "Studies side by side")."""
    path = conf_dir / "quick.yaml"
    lanes = OmegaConf.load(path).get("lanes") if path.exists() else None
    return int(lanes or 1)


def command(study: StudySpec, root: Path, quick: bool, python: str = sys.executable,
            extra: Sequence[str] = ()) -> list[str]:
    """The multirun command line of one study."""
    args = [python, "-m", f"tasks.{study.task}", "-m", f"+experiment={study.name}",
            f"study_root={root}"]
    return args + ([*quick_overrides(), *study.quick] if quick else []) + list(extra)


def pending_dirnames(study: StudySpec, root: Path, quick: bool,
                     extra: Sequence[str] = ()) -> tuple[int, list[str]]:
    """(jobs, directory names of the jobs without an ok result for their source key) of a
    study, without launching anything: the skipping sweeper's check, made here so that a
    study with nothing to redo costs no process start (with ``hydra.searchpath`` every job
    counts as pending)."""
    from knode_bench.experiments.sweeper import job_dirname, pending  # after Hydra's scan (run)

    node = OmegaConf.load(CONF_DIR / "experiment" / f"{study.name}.yaml")
    args = command(study, root, quick, extra=extra)[4:]
    jobs = grid_jobs(node.hydra.sweeper,
                     [a for a in args if not a.lstrip("+").startswith("hydra")])
    exclude = list(node.hydra.job.config.override_dirname.exclude_keys)
    todo = (jobs if any(a.lstrip("+").startswith("hydra.searchpath") for a in args)
            else pending(jobs, root / str(node.study), study.task, exclude))
    return len(jobs), [job_dirname(j, exclude) for j in todo]


def study_progress(study: StudySpec, sweep_dir: Path, names: Sequence[str]) -> watch_study:
    """The live line of a launched study (records.progress) over its pending jobs (by
    directory name), weighted by their seconds in the study's last ``jobs.parquet``."""
    weights = {}
    last = sweep_dir / "jobs.parquet"
    if last.exists():
        table = pd.read_parquet(last, columns=["job", "seconds", "reused"])
        ran = table[~table["reused"].astype(bool)]
        weights = dict(zip(ran["job"].astype(str), ran["seconds"].astype(float)))
    return watch_study(StudyProgress(study.name, list(names), weights), sweep_dir)


def refresh_meta(study: StudySpec, root: Path) -> None:
    """Rewrite a reused study's ``study.parquet`` from its experiment YAML's current ``meta``
    (metadata is in no job's hash: an edit to it reruns nothing but reaches the report)."""
    from knode_bench.records.studies import write_study_meta

    node = OmegaConf.load(CONF_DIR / "experiment" / f"{study.name}.yaml")
    sweep_dir = root / str(node.study)
    if sweep_dir.is_dir():
        meta = OmegaConf.to_container(node.meta, resolve=True)
        write_study_meta(sweep_dir, {"study": str(node.study), "task": study.task, **meta})


def run_in_process(cmd: Sequence[str]) -> int:
    """Run a study's command line (``python -m tasks.<task> ARGS``) in this process, with the
    task module as ``__main__`` (as ``python -m`` runs it); returns its exit status.

    One process for every study keeps the sweep workers (loky reuses its executor) and
    what they have imported, compiled and loaded, instead of starting Python, importing
    the package and spawning workers again per study (~5-10 s a study here; the results
    are the same, tested). A failure in the study is its exit status, as in a process of
    its own; ``--isolated`` runs each study in its own process instead.
    """
    module, args = cmd[2], list(cmd[3:])
    saved = sys.argv[:]
    sys.argv = [module, *args]
    try:
        runpy.run_module(module, run_name="__main__", alter_sys=True)
        return 0
    except SystemExit as exc:  # Hydra's and the preflight's way to report a failure
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except Exception:  # noqa: BLE001 - one study's failure is recorded, the others run
        traceback.print_exc()
        return 1
    finally:
        sys.argv = saved


def run_study(cmd: Sequence[str], isolated: bool = False) -> tuple[int, float, float]:
    """Run one study's command line here (or in a process of its own); returns
    (exit status, wall seconds, end time [s since the epoch])."""
    t0 = time.perf_counter()
    code = subprocess.run(cmd).returncode if isolated else run_in_process(cmd)
    return code, time.perf_counter() - t0, time.time()


class _watched:
    """A launched study's live line (:func:`study_progress`), closed once (whichever of the
    study's end and the pipeline's comes first); the row gets its failures and the peak
    resident memory of the pipeline and its workers. A display that fails to start is
    reported in one line and the study runs without it."""

    def __init__(self, study: StudySpec, sweep_dir: Path, names: Sequence[str],
                 row: dict) -> None:
        self.row, self.watch = row, None
        try:
            self.watch = study_progress(study, sweep_dir, names)
        except Exception as err:  # noqa: BLE001 - progress never stops a study
            print(f"[progress] {study.name}: no live line ({type(err).__name__}: {err})",
                  flush=True)

    def __enter__(self) -> "_watched":
        if self.watch is not None:
            self.watch.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        if self.watch is None:
            return
        watch, self.watch = self.watch, None
        watch.__exit__(*exc)
        self.row.update(failures=watch.progress.failures,
                        peak_rss_mb=watch.peak_rss / 2**20)


def _all_reused(root: Path, study: StudySpec) -> bool:
    """Whether the study's last sweep found every job done (its jobs.parquet says reused)."""
    path = root / study.name / "jobs.parquet"
    if not path.exists():
        return False
    jobs = pd.read_parquet(path, columns=["status", "reused"])
    return len(jobs) > 0 and bool((jobs["status"] == "ok").all() and jobs["reused"].all())


def run(scope: str, root: Path, quick: bool = False, only: Optional[Sequence[str]] = None,
        extra: Sequence[str] = (), isolated: bool = False, lanes: int = 1) -> pd.DataFrame:
    """Run the studies of ``scope`` ('paper' or 'all'); returns the timing table.
    ``isolated``: each study in a Python process of its own (else in its lane's process:
    this one for ``lanes=1``). ``lanes``: studies run at a time (module doc)."""
    # Hydra's plugin scan executes its core plugin modules again; scanned before the sweeper
    # module is imported, the sweeper's base class is the one Hydra then uses in this process
    Plugins.instance()
    found = discover()
    studies = [s for s in found if (scope == "all" or s.scope == scope)
               and (not only or s.name in only)]
    root.mkdir(parents=True, exist_ok=True)
    timing = root / "pipeline.parquet"
    earlier = ({r["study"]: r for r in pd.read_parquet(timing).to_dict("records")}
               if timing.exists() else {})
    rows: dict[str, dict] = {}
    start = time.perf_counter()
    n = len(studies)
    pool, stack = None, contextlib.ExitStack()
    if lanes > 1:
        workers = lane_workers(lanes)
        print(f"[pipeline] {lanes} studies at a time, {workers} sweep worker(s) each",
              flush=True)
        stack.enter_context(lane_environment(lanes, workers))  # for the lanes' spawn
        pool = concurrent.futures.ProcessPoolExecutor(
            lanes, mp_context=multiprocessing.get_context("spawn"), initializer=lane_init)
    running: dict[concurrent.futures.Future, tuple[int, StudySpec, dict]] = {}

    def finish(k: int, study: StudySpec, row: dict, code: int, seconds: float,
               finished: float) -> None:
        status = "ok" if code == 0 else "failed"
        row.update(status=status, returncode=code, seconds=seconds, finished=finished)
        if status == "ok" and _all_reused(root, study):
            status = "reused"
        # a study whose every job was reused keeps the time of the run that did the work
        rows[study.name] = earlier[study.name] if (status == "reused" and study.name
                                                   in earlier) else row
        print(f"[pipeline {k}/{n}] {study.name}: {status} in {seconds:.0f} s", flush=True)

    try:
        for k, study in enumerate(studies, 1):
            print(f"[pipeline {k}/{n}] {study.name} ({study.scope}): {study.title}", flush=True)
            t0 = time.perf_counter()
            row = {"study": study.name, "scope": study.scope, "task": study.task,
                   "quick": quick, "lanes": lanes}
            absent = study.missing()
            if absent:  # recorded as missing (the report says why), not as a failure
                print(f"[pipeline {k}/{n}] {study.name}: missing: {absent}", flush=True)
                rows[study.name] = {**row, "status": "missing", "error": absent,
                                    "returncode": 0, "seconds": 0.0, "finished": time.time()}
                continue
            total, names = pending_dirnames(study, root, quick, extra)
            todo = len(names)
            row.update(jobs=total, launched=todo)
            if todo == 0:
                print(f"[pipeline {k}/{n}] {study.name}: all {total} jobs done for the same "
                      "sources: reused, not launched", flush=True)
                refresh_meta(study, root)
                row.update(status="reused", returncode=0, seconds=time.perf_counter() - t0,
                           finished=time.time())
                rows[study.name] = earlier.get(study.name, row)
                continue
            cmd = command(study, root, quick, extra=extra)
            watch = stack.enter_context(_watched(study, root / study.name, names, row))
            if pool is None:
                finish(k, study, row, *run_study(cmd, isolated))
                watch.__exit__(None, None, None)
            else:
                running[pool.submit(run_study, cmd, isolated)] = (k, study, row, watch)
        for future in concurrent.futures.as_completed(running):
            k, study, row, watch = running[future]
            try:
                finish(k, study, row, *future.result())
            except Exception:  # noqa: BLE001 - a lane that died fails its study, not the rest
                traceback.print_exc()
                finish(k, study, row, 1, float("nan"), time.time())
            watch.__exit__(None, None, None)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
        stack.close()
    rows = [rows[s.name] for s in studies]
    rows_by = {r["study"]: r for r in rows}
    # the studies this run left out (--only, or the other scope: reproduce-paper after
    # reproduce-all) keep their rows, i.e. their last run's timing; removed studies go
    known = {s.name for s in found}
    ran = {r["study"]: r for r in rows}
    rows = [ran.pop(name, row) for name, row in earlier.items() if name in known or name in ran]
    rows += list(ran.values())
    table = pd.DataFrame(rows)
    # a run that only reused results leaves the table (and so the report) untouched
    changed = (list(earlier) != [r["study"] for r in rows]
               or any(r is not earlier.get(r["study"]) for r in rows))
    if len(table) and changed:
        write_parquet(table, timing)
    total = time.perf_counter() - start
    print(summary_table([rows_by[s.name] for s in studies if s.name in rows_by]), flush=True)
    failed = table[table["status"] == "failed"]["study"].tolist() if len(table) else []
    print(f"pipeline: {len(studies)} studies in {total:.0f} s"
          + (f"; FAILED: {', '.join(failed)}" if failed else "; all ok"), flush=True)
    return table


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scope", default="paper", help="paper | beyond | all")
    parser.add_argument("--root", type=Path, default=Path("outputs/studies"))
    parser.add_argument("--quick", action="store_true",
                        help="each study's tiny grid (conf/quick.yaml, then meta.quick)")
    parser.add_argument("--only", nargs="*", help="run only these studies")
    parser.add_argument("--list", action="store_true", help="print the studies and exit")
    parser.add_argument("--isolated", action="store_true",
                        help="each study in a Python process of its own (slower; same results)")
    parser.add_argument("--lanes", type=int, default=None,
                        help="studies run at a time, the cores shared out (default 1: one after "
                             "another on every core; --quick: conf/quick.yaml's lanes); same "
                             "results")
    args, extra = parser.parse_known_args(argv)
    if args.scope not in (*SCOPES, "all"):
        print(f"error: --scope={args.scope} is invalid; allowed: {', '.join(SCOPES)}, all",
              file=sys.stderr)
        return 2
    if args.list:
        for s in discover():
            if args.scope in ("all", s.scope):
                print(f"{s.order:4d}  {s.name:20s} {s.scope:7s} tasks.{s.task:18s} {s.title}")
        return 0
    if args.lanes is not None and args.lanes < 1:
        print(f"error: --lanes={args.lanes} is invalid; allowed: an integer >= 1",
              file=sys.stderr)
        return 2
    lanes = args.lanes or (quick_lanes() if args.quick else 1)
    if lanes > 1 and any(a.lstrip("+").startswith("hydra/launcher") for a in extra):
        print("[pipeline] another launcher was chosen: one study at a time (--lanes share "
              "out joblib's workers only)", flush=True)
        lanes = 1
    table = run(args.scope, args.root, args.quick, args.only, extra, args.isolated, lanes)
    return 0 if len(table) and (table["status"] != "failed").all() else 1


if __name__ == "__main__":
    sys.exit(main())
