"""Running a sweep: skip what is done, farm out the rest, save rows as they come back.

The engine is Dask distributed: a ``LocalCluster`` of single-threaded worker
processes by default, or any running scheduler (``--scheduler tcp://host:8786``,
e.g. one started by dask-jobqueue on a SLURM cluster). Dask gives what a long
sweep needs: a worker process that dies is replaced and its task retried
(``retries``), and a task that still fails comes back as an exception that
becomes that run's error row, while the other runs go on.

``InProcess`` runs the same tasks one after the other in this process; it is
for debugging a sweep (``--workers 0``) and for tests of the bookkeeping.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable, Iterable, Protocol

from buzzpy.experiments.store import ResultStore
from buzzpy.experiments.sweep import Run, Sweep
from buzzpy.experiments.task import error_row, run_task


class Backend(Protocol):
    def submit(self, run: Run, program, wall_limit_s: float) -> object: ...

    def results(self, handles: list) -> Iterable[tuple[Run, dict]]: ...

    def close(self) -> None: ...


class InProcess:
    """Runs each task when its results are asked for, here, in order."""

    def submit(self, run: Run, program, wall_limit_s: float) -> object:
        return (run, program, wall_limit_s)

    def results(self, handles: list) -> Iterable[tuple[Run, dict]]:
        for run, program, wall_limit_s in handles:
            yield run, run_task(run, program, wall_limit_s)

    def close(self) -> None:
        pass


class DaskBackend:
    """Dask distributed: a LocalCluster of ``workers`` processes, or the scheduler at ``address``."""

    def __init__(self, workers: int | None = None, address: str | None = None, retries: int = 1,
                 task: Callable = run_task, memory_limit: str | None = None):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise RuntimeError("sweeps run on Dask: pip install 'buzzpy[cluster]'") from None
        import logging
        self.retries = retries
        self.task = task
        self.cluster = None
        if address:
            self.client = Client(address)
        else:
            import dask
            # one task per worker at a time: when a worker dies, only the run it was running is
            # suspected (and retried), not runs that merely waited in its queue
            with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
                self.cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                                            processes=True, dashboard_address=":0", silence_logs=logging.ERROR,
                                            memory_limit=memory_limit or "auto")
            self.client = Client(self.cluster)
        self._runs: dict[str, Run] = {}

    def submit(self, run: Run, program, wall_limit_s: float) -> object:
        future = self.client.submit(self.task, run, program, wall_limit_s, key=f"run-{run.run_id}",
                                    retries=self.retries, pure=False)
        self._runs[future.key] = run
        return future

    def results(self, handles: list) -> Iterable[tuple[Run, dict]]:
        from distributed import as_completed
        for future in as_completed(handles):
            run = self._runs.pop(future.key)
            try:
                row = future.result()
            except Exception as err:  # noqa: BLE001 - e.g. KilledWorker: the run's worker died every try
                row = error_row(run, f"{type(err).__name__}: {err}")
            yield run, row

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def default_workers() -> int:
    import os
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


@dataclass
class SweepSummary:
    total: int
    skipped: int
    ran: int = 0
    outcomes: dict[str, int] = field(default_factory=dict)

    def lines(self) -> list[str]:
        counts = ", ".join(f"{n} {status}" for status, n in sorted(self.outcomes.items())) or "nothing new"
        return [f"{self.total} runs in the sweep: {self.skipped} already done, {self.ran} run now ({counts})"]


def compile_scripts(runs: list[Run]) -> dict[str, object]:
    """Each distinct script compiled once, here, so that workers need no copy of the files."""
    from buzzpy.compiler.driver import compile_file
    return {path: compile_file(path) for path in sorted({r.scenario["script"] for r in runs})}


def run_sweep(sweep: Sweep, store: ResultStore, backend: Backend, retry_errors: bool = False,
              progress: Callable[[int, int], object] | None = None,
              on_row: Callable[[dict], None] | None = None, limit: int | None = None) -> SweepSummary:
    """Run the sweep's unfinished runs on ``backend``, adding each row to ``store`` as it arrives."""
    done = store.finished_ids(include_failed_errors=not retry_errors)
    unfinished = [r for r in sweep.runs if r.run_id not in done]
    summary = SweepSummary(total=len(sweep.runs), skipped=len(sweep.runs) - len(unfinished))
    todo = unfinished if limit is None else unfinished[:limit]
    if not todo:
        return summary
    programs = compile_scripts(todo)
    bar = progress(len(todo), summary.skipped) if progress else None
    try:
        handles = [backend.submit(run, programs[run.scenario["script"]], sweep.wall_limit_s) for run in todo]
        for _, row in backend.results(handles):
            store.add(row)
            summary.ran += 1
            summary.outcomes[row["status"]] = summary.outcomes.get(row["status"], 0) + 1
            if on_row is not None:
                on_row(row)
            if bar is not None:
                bar.update(1)
                bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in sorted(summary.outcomes.items())))
    finally:
        store.flush()
        if bar is not None:
            bar.close()
    return summary


def progress_bar(total: int, skipped: int):
    """A tqdm bar on stderr (tqdm is part of the cluster extra), or a plain counter without it."""
    try:
        from tqdm import tqdm
    except ImportError:
        return _PlainProgress(total)
    return tqdm(total=total, desc=f"runs ({skipped} done before)", unit="run", file=sys.stderr)


class _PlainProgress:
    def __init__(self, total: int) -> None:
        self.total, self.count = total, 0

    def update(self, n: int) -> None:
        self.count += n
        print(f"{self.count}/{self.total} runs", file=sys.stderr)

    def set_postfix_str(self, text: str) -> None:
        pass

    def close(self) -> None:
        pass

