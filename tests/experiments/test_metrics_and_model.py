"""The paper's metrics on hand-made grids and trajectories, and the model's formulas."""
import math

import numpy as np
import pytest

from buzzpy.experiments import model
from buzzpy.sim.metrics import (coverage_increments, explored_fraction, free_blocks, neighbour_stats,
                                normalised_time)


def test_free_blocks_keep_any_block_with_a_free_cell():
    obstacles = np.ones((4, 6), dtype=bool)
    obstacles[0, 0] = False              # one free cell in the first 2x2 block
    obstacles[2:4, 4:6] = False          # a whole free block
    assert free_blocks(obstacles, 2).tolist() == [[True, False, False], [False, False, True]]


def test_explored_area_counts_visited_free_cells_only():
    free = np.array([[True, True], [True, False]])
    first = np.array([[0.0, np.inf], [5.0, 1.0]])        # the obstacle cell "visited" does not count
    assert explored_fraction(first, free) == pytest.approx(2 / 3)
    assert explored_fraction(first, np.zeros((2, 2), dtype=bool)) == 0.0


def test_incremental_coverage_per_window_adds_up_to_explored_area():
    free = np.ones((2, 5), dtype=bool)
    first = np.array([[0.0, 10.0, 59.0, 60.0, 130.0], [np.inf] * 5])
    steps = coverage_increments(first, free, window_s=60, end_s=180)
    assert steps == pytest.approx([0.3, 0.1, 0.1])
    assert sum(steps) == pytest.approx(explored_fraction(first, free))
    with pytest.raises(ValueError):
        coverage_increments(first, free, 0, 10)


def test_neighbour_stats_on_a_known_layout():
    # three robots on a line, 3 m apart, range 4 m: pairs (0,1) and (1,2) in range, (0,2) at 6 m not
    positions = np.array([[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]])
    distance, count = neighbour_stats(positions, 4.0)
    assert distance == pytest.approx(3.0)
    assert count == pytest.approx(4 / 3)          # 1, 2 and 1 neighbours
    assert neighbour_stats(positions, 1.0) == (None, 0.0)
    assert neighbour_stats(positions[:1], 10.0) == (None, 0.0)


def test_normalised_time_is_a_fraction_of_three_hours_twenty():
    assert normalised_time(3.33 * 3600) == pytest.approx(1.0)
    assert normalised_time(1198.8) == pytest.approx(0.1)


def test_model_reproduces_the_papers_worked_example():
    # Fig. 4 caption, 120 m: 64 egalitarian workers about 6000 s; 18 guides (+10 workers) about 533 s
    assert model.predicted_time("egalitarian", 0, 64, 120) == pytest.approx(6000)
    assert model.predicted_time("hierarchical", 18, 10, 120) == pytest.approx(533.33, abs=0.01)


def test_model_formulas():
    lam = model.intensity(10, 100.0, 0.5)
    assert lam == pytest.approx(2 * 0.1 * 0.5)
    assert model.survival(0, lam) == 1.0
    assert model.survival(1 / lam, lam) == pytest.approx(math.exp(-1))
    assert model.expected_arrival_time(10, lam) == pytest.approx(100.0)
    assert model.expected_arrival_time(1, 0.0) == math.inf
    # the Erlang density integrates to 1 and has mean n / lambda
    ts = np.linspace(1e-6, 400, 200_001)
    pdf = np.array([model.erlang_pdf(t, 3, 0.05) for t in ts[::100]])
    dt = ts[100] - ts[0]
    assert pdf.sum() * dt == pytest.approx(1.0, abs=1e-3)
    assert (pdf * ts[::100]).sum() * dt == pytest.approx(3 / 0.05, rel=1e-2)
    with pytest.raises(ValueError):
        model.intensity(1, 0.0, 1.0)


def test_run_records_carry_the_metrics(tmp_path):
    from buzzpy.sim.runner import run_scenario
    from buzzpy.sim.scenario import Scenario
    from tests.experiments.conftest import WANDER
    scenario = Scenario.from_dict({"script": WANDER, "time_limit_s": 20, "arena": {"kind": "empty", "size_m": 15},
                                   "robots": {"guides": 1, "workers": 3}})
    m = run_scenario(scenario, log=lambda *_: None)["metrics"]
    assert m["robot_cost"] == 3 + 3
    assert 0 < m["explored_area"] < 1
    assert sum(m["coverage_increments"]) == pytest.approx(m["explored_area"], abs=1e-3)
    assert m["mean_neighbour_count"] > 0 and 0 < m["mean_neighbour_distance_m"] <= 10


def test_a_mission_records_the_way_home_to_each_target_and_its_states():
    """The shortest drivable way, which the sweep's rows carry for comparing maps per metre."""
    from buzzpy.experiments.sweep import Run
    from buzzpy.experiments.task import row_from_record
    from buzzpy.sim.runner import run_scenario
    from buzzpy.sim.scenario import Scenario
    from tests.conftest import REPO
    spec = {"script": str(REPO / "scripts" / "mission.bzz"), "time_limit_s": 1,
            "arena": {"kind": "empty", "size_m": 30}, "robots": {"guides": 1, "workers": 1}}
    record = run_scenario(Scenario.from_dict(spec), log=lambda *_: None)
    (way,) = record["metrics"]["target_way_m"]
    straight = math.dist(record["arena"]["home"], record["arena"]["targets"][0])
    assert straight <= way < straight * 1.05                 # an empty arena: the straight line, in cells
    row = row_from_record(Run("r", "s", 0, {}, spec), record)
    assert row["target_way_m"] == pytest.approx(way)
    # and when some robot was first in each of the script's states: a guide explores, a worker waits
    assert row["first_in_state_s"] == {"explore": 1.0, "free": 1.0}
