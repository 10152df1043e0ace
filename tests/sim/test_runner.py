"""The collector settings around a run: ``buzzpy run`` relaxes them for its run and gives
them back, even when the run fails; a host program or a REPL that runs a world keeps its own."""
from __future__ import annotations

import gc

import pytest

from buzzpy.compiler.driver import compile_source
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.runner import RUN_GC_THRESHOLD, fewer_collections, run_world
from buzzpy.sim.scenario import Scenario
from buzzpy.sim.world import World

SEEN: list = []


def world(src: str) -> World:
    scenario = Scenario(script="r.bzz", arena=ArenaSpec("empty", 15), workers=3, seed=1, time_limit_s=2.0)
    return World(scenario, compile_source(src, "r.bzz"))


@pytest.fixture
def process_settings():
    old = gc.get_threshold()
    gc.set_threshold(500, 7, 9)
    yield (500, 7, 9)
    gc.set_threshold(*old)


def spied_world() -> World:
    w = world("function step() { set_wheels(5.0, 5.0) neighbors.broadcast('p', {.i = id}) }\n")
    w.hooks.append(type("Spy", (), {"before_control": lambda self, world: SEEN.append(gc.get_threshold())})())
    return w


def test_a_run_collects_less_often_and_gives_the_settings_back(process_settings):
    """What ``buzzpy run`` does around its run."""
    SEEN.clear()
    with fewer_collections():
        outcome, _ = run_world(spied_world())
    assert outcome.reason == "time limit"
    assert SEEN and all(t == (RUN_GC_THRESHOLD, 7, 9) for t in SEEN)
    assert gc.get_threshold() == process_settings
    assert gc.get_freeze_count() == 0


def test_a_library_caller_keeps_its_collector_settings(process_settings):
    SEEN.clear()
    run_world(spied_world())
    assert SEEN and all(t == process_settings for t in SEEN)


def test_the_settings_come_back_when_the_run_raises(process_settings):
    with pytest.raises(KeyboardInterrupt):
        with fewer_collections():
            assert gc.get_freeze_count() > 0
            raise KeyboardInterrupt
    assert gc.get_threshold() == process_settings
    assert gc.get_freeze_count() == 0


def test_a_process_that_already_collects_rarely_keeps_its_threshold():
    old = gc.get_threshold()
    try:
        gc.set_threshold(RUN_GC_THRESHOLD * 3, 10, 10)
        with fewer_collections():
            assert gc.get_threshold()[0] == RUN_GC_THRESHOLD * 3
    finally:
        gc.set_threshold(*old)


def test_objects_a_host_froze_itself_stay_frozen():
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with fewer_collections():
            pass
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


def test_a_run_on_another_thread_leaves_the_collector_alone(process_settings):
    import threading
    seen = []

    def run():
        with fewer_collections():
            seen.append((gc.get_threshold(), gc.get_freeze_count()))

    worker = threading.Thread(target=run)
    worker.start()
    worker.join(timeout=30)
    assert seen == [(process_settings, 0)]
