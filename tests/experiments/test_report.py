"""The report on synthetic results: the paper's plots exist, the tables set ours beside the paper's."""
import os

import pandas as pd
import pytest

pytest.importorskip("pyarrow")
pytest.importorskip("statsmodels")

from buzzpy.experiments import analysis  # noqa: E402
from buzzpy.experiments.report import write_report  # noqa: E402
from buzzpy.experiments.store import ResultStore  # noqa: E402


def row(i, strategy, kind, size, guides, workers, success, time_s, explored=0.5):
    return {"run_id": f"r{i}", "series": strategy, "seed": i, "strategy": strategy, "arena_kind": kind,
            "size_m": float(size), "targets": 1, "guides": guides, "workers": workers, "time_limit_s": 12000.0,
            "point": {}, "status": "success" if success else "failure",
            "reason": "done" if success else "timeout", "success": success, "error": None,
            "mission_time_s": float(time_s), "normalised_time": time_s / 11988.0, "first_detection_s": 50.0,
            "explored_area": explored, "coverage_window_s": 60.0, "coverage_increments": [0.3, 0.1, 0.05],
            "mean_neighbour_distance_m": 4.0, "mean_neighbour_count": 2.0, "robot_cost": workers + 3 * guides,
            "target_done_s": {}, "workers_at_targets": [], "bytes_sent": 100, "robot_errors": 0,
            "wall_time_s": 1.0, "host": "x"}


def _saved(rows: list[dict], path: str) -> str:
    """The rows through a results file, as a sweep writes them (dict columns come back as JSON)."""
    store = ResultStore(path, flush_every_s=0)
    for r in rows:
        store.add(r)
    store.flush()
    return path


@pytest.fixture
def results(tmp_path):
    rows, i = [], 0
    for kind in ("urban", "maze"):
        for size in (30, 60):
            for guides in (2, 4, 6):
                for seed in range(3):
                    i += 1
                    rows.append(row(i, "hierarchical", kind, size, guides, 10, True,
                                    300 * size / 30 / guides * 2 + 10 * seed))
            for workers in (10, 16, 32):
                for seed in range(3):
                    i += 1
                    rows.append(row(i, "egalitarian", kind, size, 0, workers, seed < workers // 10, 2000 + seed))
    err = row(999, "hierarchical", "urban", 30, 2, 10, False, 0)
    err.update(status="error", error="KilledWorker: boom")
    rows.append(err)
    return _saved(rows, str(tmp_path / "r.parquet"))


def test_summary_groups_and_leaves_errors_out(results):
    df = analysis.load(results)
    table = analysis.summary(df)
    one = table[(table.strategy == "hierarchical") & (table.arena_kind == "urban") & (table.size_m == 30)
                & (table.guides == 2)].iloc[0]
    assert one.runs == 3 and one.success_rate == 1.0          # the error row is not a run of the strategy
    assert one.mean_time_s == pytest.approx(310)   # 300 s plus the seeds 0, 10, 20 s
    egal = table[(table.strategy == "egalitarian") & (table.workers == 16)].iloc[0]
    assert egal.success_rate == pytest.approx(1 / 3)
    assert len(analysis.errors(df)) == 1


def test_fig5_sets_the_strategies_side_by_side_at_the_papers_cost(results):
    """Egalitarian 16 workers beside 2 guides + 10 workers (cost 16), not 32 workers beside
    them, whatever has the most runs."""
    from buzzpy.experiments.report import fig5_configurations

    table = analysis.summary(analysis.load(results))
    chosen = fig5_configurations(table)
    urban = chosen[chosen.arena == "urban 30 m"].set_index("strategy")
    assert urban.loc["egalitarian", "workers"] == 16
    assert (urban.loc["hierarchical", "guides"], urban.loc["hierarchical", "workers"]) == (2, 10)
    no_cost_16 = table[table.workers != 16]                # then the configuration with the most runs
    assert len(fig5_configurations(no_cost_16).query("strategy == 'egalitarian'")) == 4


def test_paper_and_model_columns(results):
    table = analysis.with_model(analysis.with_paper(analysis.summary(analysis.load(results))))
    hier = table[(table.strategy == "hierarchical") & (table.arena_kind == "maze") & (table.size_m == 60)
                 & (table.guides == 4)].iloc[0]
    assert hier.paper_time_s == 928
    assert hier.model_time_s == pytest.approx(60 * 60 / (2 * 4 * 0.75))


def test_anova_and_tukey_find_the_guide_effect(results):
    df = analysis.load(results)
    hier = df[df.strategy == "hierarchical"]
    anova = analysis.anova(hier)
    assert anova.loc["C(guides)", "PR(>F)"] < 0.01
    pairs = analysis.tukey(hier)
    assert len(pairs) == 3 and set(pairs.columns) >= {"group1", "group2", "reject"}


def test_report_writes_the_plots_and_the_tables(results, tmp_path):
    out = tmp_path / "report"
    path = write_report(results, str(out))
    text = open(path).read()
    for png in ("success_vs_robots.png", "time_vs_guides.png", "strategies.png", "model_vs_empirical.png",
                "coverage.png"):
        assert os.path.getsize(out / png) > 5000
        assert f"]({png})" in text
    assert "| hierarchical | maze | 60 | 4 | 10 | 3 |" in text
    assert "KilledWorker" in text and "Tukey" in text


def test_the_report_warns_when_the_runs_mix_code_versions(tmp_path):
    def report_of(rows):
        path = str(tmp_path / "mix.parquet")
        if os.path.exists(path):
            os.remove(path)
        _saved(rows, path)
        with open(write_report(path, str(tmp_path / "out"))) as f:
            return f.read()

    same = [{**row(i, "hierarchical", "urban", 30, 2, 10, True, 300), "code": "c1", "program": "p1"} for i in range(2)]
    assert "All runs made by buzzpy sources c1, mission program p1." in report_of(same)
    mixed = same + [row(7, "hierarchical", "urban", 30, 2, 10, True, 300)]       # an older row
    text = report_of(mixed)
    assert "made by 2 versions" in text
    assert "- sources c1, mission p1: 2 runs" in text and "- sources unrecorded, mission unrecorded: 1 run" in text


def test_a_sensing_or_target_series_is_its_own_configuration_and_stays_out_of_the_figures(tmp_path):
    """The doubled-sensing runs are not averaged into the 5 m ones; rows older than the
    sensing column count as 5 m; the figures take the paper's main setting."""
    old = [row(i, "egalitarian", "urban", 30, 0, 16, True, 1000) for i in range(2)]         # no sensing column
    doubled = [{**row(10 + i, "egalitarian", "urban", 30, 0, 16, True, 400), "worker_sensing_m": 10.0}
               for i in range(3)]
    two_targets = [{**row(20 + i, "egalitarian", "urban", 30, 0, 16, False, 12000), "targets": 2,
                    "worker_sensing_m": 5.0} for i in range(2)]
    path = _saved(old + doubled + two_targets, str(tmp_path / "v.parquet"))
    table = analysis.summary(analysis.load(path)).set_index(["targets", "worker_sensing_m"])
    assert table.loc[(1, 5.0), "runs"] == 2 and table.loc[(1, 5.0), "mean_time_s"] == 1000
    assert table.loc[(1, 10.0), "runs"] == 3 and table.loc[(1, 10.0), "mean_time_s"] == 400
    assert table.loc[(2, 5.0), "success_rate"] == 0
    main = analysis.main_setting(table.reset_index())
    assert list(main["runs"]) == [2]
    # the statistics over runs (ANOVA, Tukey, where the time goes) take the same runs
    assert sorted(analysis.main_runs(analysis.load(path))["run_id"]) == ["r0", "r1"]
    text = open(write_report(path, str(tmp_path / "out"))).read()
    assert "| egalitarian | urban | 30 | 0 | 16 | 1 | 10 | 3 |" in text


def test_times_compare_per_metre_of_the_way_home_to_the_target(tmp_path):
    """Two maps whose ways differ fourfold: the same time per metre, whatever the mean time."""
    rows = [{**row(1, "hierarchical", "maze", 30, 2, 10, True, 800), "target_way_m": 100.0, "estimate_error_m": 0.5},
            {**row(2, "hierarchical", "maze", 30, 2, 10, True, 200), "target_way_m": 25.0, "estimate_error_m": 1.5},
            {**row(3, "hierarchical", "maze", 30, 2, 10, False, 12000), "target_way_m": 40.0, "estimate_error_m": None},
            {**row(4, "hierarchical", "urban", 30, 2, 10, True, 300)}]        # a row from before the column
    table = analysis.summary(pd.DataFrame(rows))
    maze = table[table.arena_kind == "maze"].iloc[0]
    assert maze.target_way_m == pytest.approx(55.0)                # every run's way, failures too
    assert maze.time_per_way_s_per_m == pytest.approx(8.0)          # only the successes' times
    assert maze.estimate_error_m == pytest.approx(1.0)              # of the runs where a guide gave one
    urban = table[table.arena_kind == "urban"].iloc[0]
    assert pd.isna(urban.target_way_m) and pd.isna(urban.time_per_way_s_per_m)


def test_the_time_splits_into_search_way_home_recruiting_and_the_chains_walk(tmp_path):
    """From the first time some robot was in each of the script's states; a failed run and a
    run without those states (egalitarian) stay out."""
    states = {"explore": 1.0, "locate": 100.0, "homing": 110.0, "quorum": 160.0, "recruit": 180.0, "lead": 200.0}
    rows = [{**row(1, "hierarchical", "urban", 30, 2, 10, True, 300), "first_in_state_s": states},
            {**row(2, "hierarchical", "urban", 30, 2, 10, True, 400),
             "first_in_state_s": {k: v + 20 for k, v in states.items()}},
            {**row(3, "hierarchical", "urban", 30, 2, 10, False, 12000), "first_in_state_s": states},
            {**row(4, "egalitarian", "urban", 30, 0, 16, True, 900), "first_in_state_s": {"search": 1.0}},
            row(5, "hierarchical", "urban", 30, 4, 10, True, 250)]      # made before runs recorded states
    path = _saved(rows, str(tmp_path / "split.parquet"))
    split = analysis.time_split(analysis.load(path))
    assert len(split) == 1
    one = split.iloc[0]
    assert one.runs == 2
    assert (one.search_s, one.home_s, one.recruit_s) == (110.0, 80.0, 20.0)
    assert one.walk_s == pytest.approx((100 + 180) / 2)
    report = open(write_report(path, str(tmp_path / "out"))).read()
    assert "## Where the time goes" in report
    assert "| hierarchical | urban | 30 | 2 | 10 | 2 | 110 | 80 | 20 | 140 |" in report   # seconds, not 1e+02


def test_with_several_targets_the_time_to_find_them_counts_the_targets_never_found(tmp_path):
    """C18: each run's mean over the targets found, then over runs; the share found beside it.
    Single-target runs and rows from before the column are left out."""
    rows = [{**row(1, "hierarchical", "urban", 60, 2, 10, False, 3600), "targets": 4,
             "target_found_s": {"0": 100.0, "1": 300.0}},
            {**row(2, "hierarchical", "urban", 60, 2, 10, True, 3000), "targets": 4,
             "target_found_s": {"0": 200.0, "1": 400.0, "2": 600.0, "3": 800.0}},
            {**row(3, "hierarchical", "urban", 60, 2, 10, True, 900), "target_found_s": {"0": 50.0}},
            {**row(4, "hierarchical", "urban", 60, 2, 10, True, 950), "targets": 4}]   # before the column
    path = _saved(rows, str(tmp_path / "t.parquet"))
    found = analysis.find_times(analysis.load(path))
    assert len(found) == 1
    one = found.iloc[0]
    assert one.targets == 4 and one.runs == 2
    assert one.targets_found == pytest.approx(6 / 8)
    assert one.mean_find_time_s == pytest.approx((200 + 500) / 2)
    text = open(write_report(path, str(tmp_path / "out"))).read()
    assert "Time to find the targets" in text
    assert "find_times.png: not drawn" not in text and "Fig. 6 G): not drawn" in text   # one target count


def test_the_time_to_find_the_targets_is_drawn_against_their_number(tmp_path):
    rows = [{**row(i, "hierarchical", "urban", 60, 2, 10, True, 900), "targets": n,
             "target_found_s": {str(k): 100.0 * (k + 1) for k in range(n)}}
            for i, n in enumerate((2, 4, 8))]
    path = _saved(rows, str(tmp_path / "t.parquet"))
    found = analysis.find_times(analysis.load(path))
    assert list(found["mean_find_time_s"]) == [150.0, 250.0, 450.0]
    out = tmp_path / "out"
    text = open(write_report(path, str(out))).read()
    assert "![Time to find the targets against their number (paper Fig. 6 G)](find_times.png)" in text
    assert (out / "find_times.png").stat().st_size > 0
