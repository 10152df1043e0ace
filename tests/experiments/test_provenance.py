"""Every results row says which code made it, and a file that mixes code versions says so."""
import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("pyarrow")

import buzzpy  # noqa: E402
from buzzpy import provenance  # noqa: E402
from buzzpy.experiments.runner import InProcess, run_sweep  # noqa: E402
from buzzpy.experiments.store import ResultStore, read_rows  # noqa: E402
from buzzpy.experiments.sweep import expand  # noqa: E402
from tests.experiments.conftest import WANDER  # noqa: E402

FINGERPRINT = "from buzzpy import provenance; print(provenance.code_fingerprint())"


def test_the_fingerprint_covers_the_simulator_and_not_the_hardware_layer():
    names = [name for name, _ in provenance._sources()]
    assert "buzzpy/vm/interp.py" in names and "buzzpy.sim/world.py" in names
    assert "buzzpy/behaviours/explorer.py" in names
    assert not any("hal" in name.split("/")[0] or name.startswith("buzzpy/hal/") for name in names)
    assert names == sorted(names) and len(names) == len(set(names))


def _wheel_layout(folder) -> str:
    """buzzpy as a wheel installs it: the simulator a real folder inside the package."""
    package = os.path.dirname(os.path.abspath(buzzpy.__file__))
    sim = provenance._package_folder("buzzpy.sim")
    ignore = shutil.ignore_patterns("__pycache__", "sim", "hal")
    shutil.copytree(package, folder / "buzzpy", ignore=ignore)
    shutil.copytree(sim, folder / "buzzpy" / "sim", ignore=shutil.ignore_patterns("__pycache__"))
    return str(folder)


def _fingerprint_in(pythonpath: str) -> str:
    done = subprocess.run([sys.executable, "-c", FINGERPRINT], env={**os.environ, "PYTHONPATH": pythonpath},
                          capture_output=True, text=True, timeout=60, cwd=pythonpath)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_the_same_code_has_the_same_fingerprint_however_installed_and_an_edit_changes_it(tmp_path):
    wheel = _wheel_layout(tmp_path)
    assert _fingerprint_in(wheel) == provenance.code_fingerprint()
    with open(tmp_path / "buzzpy" / "sim" / "world.py", "a") as f:
        f.write("\n# an edit\n")
    assert _fingerprint_in(wheel) != provenance.code_fingerprint()


def test_sweep_rows_carry_the_version_the_sources_and_the_mission(tmp_path):
    out = str(tmp_path / "r.parquet")
    base = {"script": WANDER, "time_limit_s": 2, "arena": {"kind": "empty"}}
    run_sweep(expand({"base": base}), ResultStore(out), InProcess())
    (row,) = read_rows(out)
    assert row["buzzpy_version"] == buzzpy.__version__
    assert row["code"] == provenance.code_fingerprint()
    from buzzpy.compiler.driver import compile_file
    assert row["program"] == provenance.program_fingerprint(compile_file(WANDER).to_bo())


def test_a_file_resumed_from_rows_without_the_columns_keeps_them_for_new_rows(tmp_path):
    out = str(tmp_path / "r.parquet")
    old = ResultStore(out, flush_every_s=0)
    old.add({"run_id": "old", "series": "s", "seed": 0, "status": "success"})   # made before the columns
    old.flush()
    store = ResultStore(out, flush_every_s=0)
    store.add({"run_id": "new", "series": "s", "seed": 1, "status": "success", "code": "abc"})
    store.flush()
    rows = {r["run_id"]: r for r in read_rows(out)}
    assert rows["new"]["code"] == "abc" and rows["old"]["code"] is None
