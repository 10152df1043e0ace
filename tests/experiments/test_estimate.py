"""The dry run's cost estimate: runs left judged by the wall times of finished runs like them."""
import json

from buzzpy.experiments.estimate import duration, estimate, total
from buzzpy.experiments.sweep import expand
from tests.experiments.conftest import WANDER


def _sweep():
    return expand({"name": "t", "seeds": 3, "base": {"script": WANDER, "arena": {"kind": "empty", "size_m": 15}},
                   "series": [{"name": "small", "grid": {"robots.workers": [2, 3]}},
                              {"name": "big", "set": {"arena.size_m": 30}}]})


def _row(run, wall):
    return {"run_id": run.run_id, "series": run.series, "size_m": run.scenario["arena"]["size_m"],
            "point": json.dumps(run.point, sort_keys=True), "wall_time_s": wall}


def test_runs_left_are_judged_by_their_grid_point_then_their_series_size():
    sweep = _sweep()
    small = [r for r in sweep.runs if r.series == "small"]
    two = [r for r in small if r.point["robots.workers"] == 2]
    three = [r for r in small if r.point["robots.workers"] == 3]
    rows = [_row(two[0], 100.0), _row(two[1], 300.0), _row(three[0], 50.0)]
    est = estimate(sweep.runs, rows, {r["run_id"] for r in rows})
    # two[2] costs what its point's runs cost (200 s); three[1:] what theirs did (50 s each)
    assert est["small"].left == 3 and est["small"].judged == 3
    assert est["small"].core_s == 200.0 + 50.0 + 50.0
    assert est["big"].left == 3 and est["big"].judged == 0      # nothing like it has run
    assert "no finished run like them" in est["big"].describe()
    whole = total(est)
    assert (whole.left, whole.judged, whole.core_s) == (6, 3, 300.0)
    assert "for 3 of them (3 with no finished run like them)" in whole.describe()


def test_a_point_never_run_takes_its_series_time_at_the_same_size():
    sweep = _sweep()
    two = [r for r in sweep.runs if r.series == "small" and r.point["robots.workers"] == 2]
    rows = [_row(r, 30.0) for r in two]
    est = estimate(sweep.runs, rows, {r["run_id"] for r in rows})
    assert est["small"].left == 3 and est["small"].core_s == 90.0     # the 3-worker runs, judged at 30 s
    assert est["small"].describe() == ", about 2 core-minutes"
    assert estimate(sweep.runs, rows + [_row(r, 1.0) for r in sweep.runs], {r.run_id for r in sweep.runs})["big"].describe() == ""


def test_durations_read_in_the_unit_that_suits_them():
    assert duration(20) == "1 minute"
    assert duration(2400, "core-") == "40 core-minutes"
    assert duration(3.25 * 3600, "core-") == "3.2 core-hours"
    assert duration(50 * 3600) == "50 hours"
