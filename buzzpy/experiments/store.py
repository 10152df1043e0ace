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


class StoreError(ValueError):
    """A results path that cannot be used; nothing has been written to it."""


REQUIRED_COLUMNS = ("run_id", "series", "seed", "status")   # what every sweep's rows have


def read_rows(path: str) -> list[dict]:
    """The rows of an existing results file, or [] when there is none yet. A folder, a file
    that is not Parquet, or the results of something else are refused, untouched."""
    if os.path.isdir(path):
        raise StoreError(f"'{path}' is a folder: give the results file's name (e.g. {path.rstrip('/')}/results.parquet)")
    if not os.path.exists(path):
        return []
    _, pq = _pyarrow()
    try:
        table = pq.read_table(path)
    except Exception as err:   # noqa: BLE001 - pyarrow's errors for a file that is not Parquet vary
        raise StoreError(f"'{path}' is not a results file of buzzpy's ({err}); nothing was written") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in table.column_names]
    if missing:
        raise StoreError(f"'{path}' holds other results (no {', '.join(missing)} column); "
                         "give another file name, nothing was written")
    return table.to_pylist()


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
        table = pa.Table.from_pylist(_same_columns([_parquet_safe(r) for r in self.rows]))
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


def _same_columns(rows: list[dict]) -> list[dict]:
    """Every row with every column any row has (None where it lacks one). pyarrow takes the
    columns from the first row alone, and a file that resumes rows made by older code, which
    lacked a newer column, would silently lose that column from every new row."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    return [{c: r.get(c) for c in columns} for r in rows]
