"""A sweep task that kills its worker process, to test that a sweep survives worker deaths.

It lives in its own importable module because Dask's worker processes must be
able to import the function they run.
"""
import os

from buzzpy.experiments.task import run_task


def die_for_seed_1(run, program, wall_limit_s):
    """Seed 1 always kills its worker; every other run is an ordinary run."""
    if run.seed == 1:
        os._exit(1)
    return run_task(run, program, wall_limit_s)


def die_once(run, program, wall_limit_s):
    """Kill the worker the first time each run is tried (a marker file remembers), then run normally."""
    marker = os.path.join(os.environ["BUZZPY_TEST_MARKERS"], run.run_id)
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return run_task(run, program, wall_limit_s)
