"""``buzzpy sweep SWEEP.toml``: run a grid of missions x seeds in parallel, saving a Parquet row per run.

``[--workers N]`` worker processes on this machine (a Dask LocalCluster; 0 runs
in this process, for debugging), or ``[--scheduler ADDRESS]`` a running Dask
scheduler. ``[-o results.parquet]`` is where rows go; runs already in it are
skipped, so an interrupted sweep resumes where it stopped. ``[--only KEY=VALUE]`` runs
part of a sweep (a series, an arena kind, a number of guides) into the same file.
"""
from __future__ import annotations

import os
import signal
import sys
from contextlib import contextmanager

from buzzpy.cli.common import report
from buzzpy.errors import BuzzError


class Stopped(BaseException):
    """The sweep was asked to stop: SIGTERM, which batch systems send at the end of a job's
    time and ``kill`` sends by default. Not an ``Exception``, as ``KeyboardInterrupt`` is not:
    a run in this process that it interrupts is not recorded as a broken run."""


class StopRequest:
    """SIGTERM ends the sweep as Ctrl-C does, saving every finished run (Python's default
    for SIGTERM is to die at once, losing the rows not yet written).

    The handler raises ``Stopped`` wherever the main thread is, and Python drops an
    exception raised while it runs a finaliser (pymunk frees its spaces in one), so the
    request is also remembered and raised again once the next run is saved (``check``).
    Python would print the dropped one as "Exception ignored in ... Traceback": a stop that
    is remembered is no error to show, so that report is left out."""

    def __init__(self) -> None:
        self.requested = False

    @contextmanager
    def handled(self):
        def stop(signum, frame):
            self.requested = True
            raise Stopped()

        def unraisable(report) -> None:
            if not isinstance(report.exc_value, Stopped):
                previous_hook(report)

        previous, previous_hook = signal.signal(signal.SIGTERM, stop), sys.unraisablehook
        sys.unraisablehook = unraisable
        try:
            yield self
        finally:
            signal.signal(signal.SIGTERM, previous)
            sys.unraisablehook = previous_hook

    def check(self) -> None:
        if self.requested:
            raise Stopped()


def add_arguments(p) -> None:
    p.add_argument("sweep", help="the sweep file (see sweeps/ for the paper's)")
    p.add_argument("-o", "--output", metavar="RESULTS.parquet",
                   help="the results file (default: SWEEPNAME.parquet here)")
    p.add_argument("--workers", type=int, help="worker processes on this machine (default: one per core; "
                   "0: run here, one after the other)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://head:8786")
    p.add_argument("--retries", type=int, default=1, help="times a run is retried when its worker dies (default 1)")
    p.add_argument("--retry-errors", action="store_true", help="run again the runs recorded as errors")
    p.add_argument("--limit", type=int, help="run at most this many of the unfinished runs")
    p.add_argument("--only", action="append", default=[], metavar="KEY=VALUE",
                   help="only the runs with this series, seed or grid value (repeatable: all must "
                   "match), e.g. --only series=hierarchical-30 --only arena.kind=street")
    p.add_argument("--dry-run", action="store_true", help="list what would run, run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no line per run")


def run(args) -> int:
    from buzzpy.experiments.store import ResultStore, StoreError
    from buzzpy.experiments.sweep import SweepError, load, select
    from buzzpy.sim.scenario import ScenarioError
    try:
        sweep = load(args.sweep)
        if args.only:
            sweep = select(sweep, args.only)
    except (SweepError, ScenarioError) as err:
        print(f"buzzpy sweep: {err}", file=sys.stderr)
        return 2
    output = args.output or f"{sweep.name}.parquet"
    try:
        store = ResultStore(output)
    except (RuntimeError, StoreError) as err:
        print(f"buzzpy sweep: {err}", file=sys.stderr)
        return 2
    except Exception as err:  # noqa: BLE001 - e.g. not a Parquet file
        print(f"buzzpy sweep: cannot read the results file '{output}': {err}", file=sys.stderr)
        return 2
    if args.dry_run:
        return dry_run(sweep, store, args.retry_errors)
    return execute(args, sweep, store, output)


def dry_run(sweep, store, retry_errors: bool) -> int:
    """What is left to run, series by series, and the core-hours it should take judged from
    the finished runs like it (see buzzpy.experiments.estimate)."""
    from buzzpy.experiments.estimate import duration, estimate, total
    done = store.finished_ids(include_failed_errors=not retry_errors)
    estimates = estimate(sweep.runs, store.rows, done)
    for name in sweep.series:
        runs = [r for r in sweep.runs if r.series == name]
        est = estimates.get(name)
        left = est.left if est else 0
        print(f"{name}: {len(runs)} runs, {left} to do{est.describe() if est else ''}")
    whole = total(estimates)
    print(f"total: {len(sweep.runs)} runs, {whole.left} to do{whole.describe()}")
    if whole.judged:
        cores = os.cpu_count() or 1
        print(f"(with one worker per core of this machine's {cores}, about {duration(whole.core_s / cores)} for the judged runs)")
    return 0


def execute(args, sweep, store, output: str) -> int:
    from buzzpy.experiments.runner import DaskBackend, InProcess, progress_bar, run_sweep
    from buzzpy.experiments.task import describe
    if args.workers is not None and args.workers < 0:
        print("buzzpy sweep: --workers must be 0 or more", file=sys.stderr)
        return 2
    try:
        backend = (InProcess() if args.workers == 0 and not args.scheduler
                   else DaskBackend(args.workers, args.scheduler, retries=args.retries))
    except (RuntimeError, OSError) as err:
        print(f"buzzpy sweep: {err}", file=sys.stderr)
        return 2
    show = not args.quiet and sys.stderr.isatty()

    stop = StopRequest()

    def on_row(row: dict) -> None:
        if not args.quiet and not show:
            print(describe(row), file=sys.stderr)
        stop.check()

    try:
        with stop.handled():
            summary = run_sweep(sweep, store, backend, retry_errors=args.retry_errors,
                                progress=progress_bar if show else None, on_row=on_row, limit=args.limit)
    except BuzzError as err:          # the sweep's script does not compile
        return report(err)
    except (KeyboardInterrupt, Stopped) as err:
        how = "stopped (SIGTERM)" if isinstance(err, Stopped) else "interrupted"
        print(f"\n{how}: {len(store.rows)} runs are saved in {output}; run the same command to resume",
              file=sys.stderr)
        return 128 + (signal.SIGTERM if isinstance(err, Stopped) else signal.SIGINT)
    finally:
        backend.close()
    for line in summary.lines():
        print(line)
    print(f"results: {os.path.abspath(output)}")
    return 0
