"""A real sweep on a Dask LocalCluster: results come back, and a dying worker costs only its run."""
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

import dask  # noqa: E402

from buzzpy.experiments.runner import DaskBackend, run_sweep  # noqa: E402
from buzzpy.experiments.store import ResultStore, read_rows  # noqa: E402
from buzzpy.experiments.sweep import load  # noqa: E402
from tests.experiments import dying_task  # noqa: E402

# A LocalCluster left with no worker and queued tasks once hung the suite: each test has a
# timeout of its own (the runner closes its cluster in a finally).
pytestmark = pytest.mark.timeout(180)


def test_tiny_sweep_on_a_local_cluster(sweep_file, tmp_path):
    sweep = load(sweep_file)
    out = str(tmp_path / "r.parquet")
    backend = DaskBackend(workers=2)
    try:
        summary = run_sweep(sweep, ResultStore(out), backend)
    finally:
        backend.close()
    rows = read_rows(out)
    assert summary.ran == 8 and len(rows) == 8
    assert {r["status"] for r in rows} == {"completed"}
    assert all(r["mission_time_s"] == pytest.approx(3.0) and 0 < r["explored_area"] < 1 for r in rows)
    assert all(r["robot_cost"] == r["workers"] + 3 * r["guides"] for r in rows)


def test_worker_deaths_cost_only_their_runs(sweep_file, tmp_path, monkeypatch):
    monkeypatch.setenv("BUZZPY_TEST_MARKERS", str(tmp_path))
    sweep = load(sweep_file)
    out = str(tmp_path / "r.parquet")
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        backend = DaskBackend(workers=2, task=dying_task.die_for_seed_1)
        try:
            run_sweep(sweep, ResultStore(out), backend)
        finally:
            backend.close()
    rows = {(r["workers"], r["guides"], r["seed"]): r for r in read_rows(out)}
    assert len(rows) == 8
    for (_, _, seed), row in rows.items():
        if seed == 1:
            assert row["status"] == "error" and "KilledWorker" in row["error"]
        else:
            assert row["status"] == "completed"


def test_a_worker_that_dies_once_is_retried(tmp_path, monkeypatch):
    from tests.experiments.conftest import tiny_sweep
    monkeypatch.setenv("BUZZPY_TEST_MARKERS", str(tmp_path))
    sweep = load(tiny_sweep(tmp_path, seeds=1))
    sweep.runs[:] = sweep.runs[:2]
    out = str(tmp_path / "r.parquet")
    backend = DaskBackend(workers=2, task=dying_task.die_once)
    try:
        run_sweep(sweep, ResultStore(out), backend)
    finally:
        backend.close()
    assert [r["status"] for r in read_rows(out)] == ["completed", "completed"]
