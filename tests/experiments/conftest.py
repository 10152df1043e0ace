import os

import pytest

HERE = os.path.dirname(__file__)
WANDER = os.path.normpath(os.path.join(HERE, "..", "..", "bench", "sim", "wander.bzz"))


def tiny_sweep(tmp_path, seeds=2, extra=""):
    """A sweep of 8 short runs of the wander script in an empty 15 m arena."""
    path = tmp_path / "tiny.toml"
    path.write_text(f'''
name = "tiny"
seeds = {seeds}
wall_limit_s = 120
[base]
script = "{WANDER}"
time_limit_s = 3
[base.arena]
kind = "empty"
size_m = 15
[[series]]
name = "grid"
grid = {{ "robots.workers" = [2, 3], robots.guides = [0, 1] }}
{extra}
''')
    return str(path)


@pytest.fixture
def sweep_file(tmp_path):
    return tiny_sweep(tmp_path)
