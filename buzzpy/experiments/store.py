"""The results file: one Parquet row per finished run, rewritten as runs finish.

Parquet files cannot be appended to in place, so the store keeps the rows in
memory and writes the whole file again (to a temporary name, then an atomic
rename) at most every ``flush_every_s`` seconds and when the sweep ends. An
interrupted sweep therefore loses at most the last few seconds of results, and
a reader never sees a half-written file. A few thousand rows take a few tens of
milliseconds to write, next to missions that take seconds to minutes each.
"""
from __future__ import annotations

import json
import os
import time


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise RuntimeError("sweeps write Parquet with pyarrow: pip install 'buzzpy[cluster]'") from None
    return pa, pq


def read_rows(path: str) -> list[dict]:
    """The rows of an existing results file, or [] when there is none yet."""
    if not os.path.exists(path):
        return []
    _, pq = _pyarrow()
    return pq.read_table(path).to_pylist()


class ResultStore:
    def __init__(self, path: str, flush_every_s: float = 5.0):
        self.path = path
        self.flush_every_s = flush_every_s
        self.rows: list[dict] = read_rows(path)
        self._last_flush = time.monotonic()
        self._dirty = False

    def finished_ids(self, include_failed_errors: bool = True) -> set[str]:
        """Runs that need not run again. A run that crashed (status "error") counts as
        finished unless ``include_failed_errors`` is False (``--retry-errors``)."""
        return {r["run_id"] for r in self.rows if include_failed_errors or r.get("status") != "error"}

    def add(self, row: dict) -> None:
        self.rows = [r for r in self.rows if r["run_id"] != row["run_id"]] + [row]
        self._dirty = True
        if time.monotonic() - self._last_flush >= self.flush_every_s:
            self.flush()

    def flush(self) -> None:
        if not self._dirty:
            return
        pa, pq = _pyarrow()
        table = pa.Table.from_pylist([_parquet_safe(r) for r in self.rows])
        folder = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(folder, exist_ok=True)
        partial = self.path + ".partial"
        pq.write_table(table, partial)
        os.replace(partial, self.path)
        self._last_flush = time.monotonic()
        self._dirty = False


def _parquet_safe(row: dict) -> dict:
    """Parquet columns need one type each: nested dicts (per-target times, the point) become JSON text."""
    return {k: json.dumps(v, sort_keys=True) if isinstance(v, dict) else v for k, v in row.items()}
