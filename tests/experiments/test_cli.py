"""``buzzpy sweep`` and ``buzzpy report`` as a user runs them; dask stays out of the other commands."""
import subprocess
import sys

import pytest

pytest.importorskip("pyarrow")

from tests.e2e.test_cli import buzzpy  # noqa: E402


def test_sweep_dry_run_then_run_then_resume_then_report(sweep_file, tmp_path):
    p = buzzpy("sweep", sweep_file, "--dry-run")
    assert p.returncode == 0 and "total: 8 runs, 8 to do" in p.stdout
    p = buzzpy("sweep", sweep_file, "--workers", "0", "--limit", "3", "-o", "r.parquet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "0 already done, 3 run now (3 completed)" in p.stdout
    assert p.stderr.count("completed (time limit)") == 3          # one line per run without a terminal
    p = buzzpy("sweep", sweep_file, "--dry-run", "-o", "r.parquet", cwd=tmp_path)
    assert "5 to do, about " in p.stdout and "core-minute" in p.stdout   # judged by the 3 finished runs' times
    p = buzzpy("sweep", sweep_file, "--workers", "2", "-o", "r.parquet", cwd=tmp_path)
    assert p.returncode == 0 and "3 already done, 5 run now" in p.stdout, p.stderr
    p = buzzpy("report", "r.parquet", "-o", "rep", cwd=tmp_path)
    assert p.returncode == 0 and (tmp_path / "rep" / "report.md").exists()
    assert "8 runs" in (tmp_path / "rep" / "report.md").read_text()


def test_only_runs_part_of_a_sweep_into_the_same_results(sweep_file, tmp_path):
    p = buzzpy("sweep", sweep_file, "--workers", "0", "--only", "robots.workers=3", "--only", "robots.guides=1",
               "-o", "r.parquet", cwd=tmp_path)
    assert p.returncode == 0 and "0 already done, 2 run now" in p.stdout, p.stderr
    p = buzzpy("sweep", sweep_file, "--dry-run", "-o", "r.parquet", cwd=tmp_path)
    assert "total: 8 runs, 6 to do" in p.stdout        # the same runs as in the whole sweep
    p = buzzpy("sweep", sweep_file, "--dry-run", "--only", "robots.colour=red", cwd=tmp_path)
    assert p.returncode == 2 and "no series sets 'robots.colour'" in p.stderr and "robots.guides" in p.stderr
    p = buzzpy("sweep", sweep_file, "--dry-run", "--only", "robots.workers=7", cwd=tmp_path)
    assert p.returncode == 2 and "no run of sweep 'tiny' matches" in p.stderr


def test_bad_input_gets_a_clear_error(tmp_path):
    (tmp_path / "bad.toml").write_text("seeds = [\n")
    p = buzzpy("sweep", "bad.toml", cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.startswith("buzzpy sweep: ") and "Traceback" not in p.stderr
    p = buzzpy("sweep", "missing.toml", cwd=tmp_path)
    assert p.returncode == 2 and "cannot read sweep" in p.stderr
    p = buzzpy("report", "missing.parquet", cwd=tmp_path)
    assert p.returncode == 2 and "no results file" in p.stderr
    (tmp_path / "junk.parquet").write_bytes(b"not parquet")
    (tmp_path / "ok.toml").write_text(f'[base]\nscript = "x.bzz"\n')
    p = buzzpy("sweep", "ok.toml", "-o", "junk.parquet", cwd=tmp_path)
    assert p.returncode == 2 and "is not a results file" in p.stderr
    assert (tmp_path / "junk.parquet").read_bytes() == b"not parquet"          # untouched
    (tmp_path / "out").mkdir()
    p = buzzpy("sweep", "ok.toml", "-o", "out", cwd=tmp_path)
    assert p.returncode == 2 and "'out' is a folder" in p.stderr
    import pyarrow as pa
    import pyarrow.parquet as pq
    pq.write_table(pa.table({"x": [1, 2]}), tmp_path / "other.parquet")
    p = buzzpy("sweep", "ok.toml", "-o", "other.parquet", cwd=tmp_path)
    assert p.returncode == 2 and "holds other results" in p.stderr
    assert pq.read_table(tmp_path / "other.parquet").to_pylist() == [{"x": 1}, {"x": 2}]   # nothing lost
    (tmp_path / "bad.bzz").write_text("function step() { x = \n")
    (tmp_path / "badscript.toml").write_text('[base]\nscript = "bad.bzz"\n')
    p = buzzpy("sweep", "badscript.toml", "--workers", "0", "-o", "b.parquet", cwd=tmp_path)
    assert p.returncode == 1 and "bad.bzz:1:" in p.stderr and "^" in p.stderr and "Traceback" not in p.stderr


def test_run_does_not_import_dask_or_pandas():
    code = ("import sys; from buzzpy.cli.main import build_parser; build_parser(); "
            "import buzzpy.sim.runner, buzzpy.sim.world; "
            "print(sorted(m for m in ('dask', 'distributed', 'pandas', 'pyarrow', 'statsmodels') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_sigterm_stops_a_sweep_keeping_its_finished_runs(tmp_path):
    import signal
    import time

    from tests.experiments.conftest import tiny_sweep
    sweep = tiny_sweep(tmp_path, seeds=6)          # 24 runs, a second or so each
    p = subprocess.Popen([sys.executable, "-m", "buzzpy", "sweep", sweep, "--workers", "0", "-o", "r.parquet"],
                         cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         stdin=subprocess.DEVNULL)
    try:
        first = p.stderr.readline()                  # one line per finished run without a terminal
        assert "completed" in first, first
        time.sleep(0.3)
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 128 + signal.SIGTERM
    assert "stopped (SIGTERM)" in err and "run the same command to resume" in err and "Traceback" not in err
    saved = int(err.split("stopped (SIGTERM): ")[1].split()[0])
    assert 1 <= saved < 24
    resumed = buzzpy("sweep", sweep, "--dry-run", "-o", "r.parquet", cwd=tmp_path)
    assert f"total: 24 runs, {24 - saved} to do" in resumed.stdout
    import pyarrow.parquet as pq
    statuses = [r["status"] for r in pq.read_table(tmp_path / "r.parquet").to_pylist()]
    assert len(statuses) == saved and "error" not in statuses      # the run it cut short is not a broken run


def test_a_sigterm_dropped_where_it_landed_still_stops_the_sweep_once_the_next_run_is_saved(monkeypatch):
    """Python drops an exception raised in a finaliser (pymunk frees its spaces in one); a
    SIGTERM that lands in one must still stop the sweep, at the next saved run, not be lost,
    and not be printed as an error ("Exception ignored in ... Traceback": seen in a CI run)."""
    import gc
    import os
    import signal
    import sys
    import time

    from buzzpy.cli.sweep_cmd import Stopped, StopRequest

    class SignalledWhileFreed:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.5)                        # the handler runs here, inside the finaliser

    reported = []                                  # what Python would print as "Exception ignored in"
    monkeypatch.setattr(sys, "unraisablehook", reported.append)
    stop = StopRequest()
    stop.check()                                   # nothing asked yet
    before, hook = signal.getsignal(signal.SIGTERM), sys.unraisablehook
    with stop.handled():
        SignalledWhileFreed()                      # freed at once: Python drops the Stopped
        gc.collect()
        assert stop.requested
        with pytest.raises(Stopped):
            stop.check()
    assert reported == []
    assert signal.getsignal(signal.SIGTERM) is before and sys.unraisablehook is hook   # both put back
