"""Sweep files expand to the runs a user expects, and re-running resumes instead of repeating."""
import pytest

pytest.importorskip("pyarrow")

from buzzpy.experiments.runner import InProcess, run_sweep  # noqa: E402
from buzzpy.experiments.store import ResultStore, read_rows  # noqa: E402
from buzzpy.experiments.sweep import SweepError, expand, load  # noqa: E402
from tests.experiments.conftest import WANDER, tiny_sweep  # noqa: E402


def test_grid_times_seeds_gives_every_combination(sweep_file):
    sweep = load(sweep_file)
    assert len(sweep.runs) == 2 * 2 * 2
    combos = {(r.scenario["robots"]["workers"], r.scenario["robots"]["guides"], r.seed) for r in sweep.runs}
    assert combos == {(w, g, s) for w in (2, 3) for g in (0, 1) for s in (0, 1)}
    assert all(r.scenario["arena"]["seed"] == r.seed for r in sweep.runs)   # a new arena per seed
    assert len({r.run_id for r in sweep.runs}) == 8


def test_series_union_set_values_and_overlap_done_once():
    data = {"seeds": [5], "base": {"script": WANDER, "arena": {"kind": "empty", "size_m": 15}},
            "series": [{"name": "a", "set": {"params.strategy": "x"}, "grid": {"robots.workers": [1, 2]}},
                       {"name": "b", "set": {"params.strategy": "x", "robots.workers": 2}}]}
    sweep = expand(data)
    assert [(r.series, r.scenario["robots"]["workers"]) for r in sweep.runs] == [("a", 1), ("a", 2)]
    assert all(r.scenario["params"] == {"strategy": "x"} and r.seed == 5 for r in sweep.runs)


def test_run_ids_follow_the_scenario():
    base = {"script": WANDER, "arena": {"kind": "empty"}}
    one = expand({"base": base}).runs[0].run_id
    assert expand({"base": base}).runs[0].run_id == one
    assert expand({"base": {**base, "time_limit_s": 9}}).runs[0].run_id != one


@pytest.mark.parametrize("data, words", [
    ({"seeds": 0}, "seeds"),
    ({"series": [{"grid": {"robots.workers": 3}}]}, "non-empty list"),
    ({"series": [{"grid": {"robots.legs": [1]}}]}, "unknown"),
    ({"colour": "red"}, "unknown sweep settings"),
    ({"series": [{"set": {"robots.workers": -1}}]}, "at least one robot"),
])
def test_bad_sweeps_say_what_is_wrong(data, words):
    data.setdefault("base", {"script": WANDER})
    with pytest.raises(SweepError, match=words):
        expand(data)


def test_interrupted_sweep_resumes_with_only_the_missing_runs(sweep_file, tmp_path):
    sweep = load(sweep_file)
    out = str(tmp_path / "r.parquet")
    store = ResultStore(out, flush_every_s=0)

    def interrupt_after_three(row, seen=[]):
        seen.append(row)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep, store, InProcess(), on_row=interrupt_after_three)
    saved = read_rows(out)
    assert len(saved) == 3                          # what finished before the interrupt is on disk

    ran = []
    summary = run_sweep(sweep, ResultStore(out), InProcess(), on_row=ran.append)
    assert summary.skipped == 3 and summary.ran == 5
    assert {r["run_id"] for r in ran}.isdisjoint({r["run_id"] for r in saved})
    rows = read_rows(out)
    assert sorted(r["run_id"] for r in rows) == sorted(r.run_id for r in sweep.runs)
    assert run_sweep(sweep, ResultStore(out), InProcess()).ran == 0


def test_a_run_that_raises_is_recorded_and_the_sweep_goes_on(tmp_path):
    broken = tmp_path / "broken.bzz"
    broken.write_text("function init() { }\nfunction step() { x = nil + 1 }\n")
    data = {"seeds": 1, "base": {"script": str(broken), "time_limit_s": 2, "arena": {"kind": "empty"}},
            "series": [{"name": "a", "grid": {"robots.workers": [1, 2]}}]}
    sweep = expand(data)
    out = str(tmp_path / "r.parquet")
    run_sweep(sweep, ResultStore(out), InProcess())
    rows = read_rows(out)
    assert len(rows) == 2
    # a Buzz runtime error stops the robots; the run ends and says so, it is not a crash
    assert all(r["status"] == "failure" and r["robot_errors"] >= 1 for r in rows)


def test_a_run_whose_scenario_cannot_be_built_is_an_error_row(tmp_path):
    from buzzpy.experiments.task import run_task
    data = {"base": {"script": WANDER, "time_limit_s": 2, "arena": {"kind": "empty", "size_m": 1}},
            "series": [{"set": {"robots.workers": 500}}]}
    run = expand(data).runs[0]
    from buzzpy.compiler.driver import compile_file
    row = run_task(run, compile_file(WANDER))
    assert row["status"] == "error" and "room" in row["error"] and row["success"] is False


def test_wall_time_limit_ends_a_run_as_an_error(tmp_path):
    data = {"wall_limit_s": 0.0001, "base": {"script": WANDER, "time_limit_s": 30, "arena": {"kind": "empty"}}}
    sweep = expand(data)
    out = str(tmp_path / "r.parquet")
    run_sweep(sweep, ResultStore(out), InProcess())
    (row,) = read_rows(out)
    assert row["status"] == "error" and row["error"].startswith("wall time limit")
    assert row["mission_time_s"] < 30
    # errors are finished runs, unless asked to retry them
    assert run_sweep(sweep, ResultStore(out), InProcess()).ran == 0
    assert run_sweep(sweep, ResultStore(out), InProcess(), retry_errors=True).ran == 1


def test_every_shipped_sweep_loads_and_names_only_parameters_that_are_read(request):
    """A misspelt parameter in a sweep file would be ignored by every one of its runs: each
    one must be a global the mission script names or one its host reads, as ``buzzpy run
    --param`` checks."""
    from pathlib import Path

    from buzzpy.sim.runner import HOST_PARAMS
    from buzzpy.compiler.driver import compile_file

    root = Path(request.config.rootpath)
    files = sorted((root / "sweeps").glob("*.toml"))
    assert files
    read_by = {}
    for path in files:
        for run in load(str(path)).runs:
            script = run.scenario["script"]
            if script not in read_by:
                read_by[script] = set(compile_file(script).strings) | HOST_PARAMS
            unread = set(run.scenario.get("params", {})) - read_by[script]
            assert not unread, f"{path.name}, series {run.series}: {sorted(unread)} never read"
