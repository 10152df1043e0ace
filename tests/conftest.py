"""Shared fixtures: where the conformance material is, and a runner for Buzz snippets."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

REPO = Path(__file__).resolve().parent.parent

# Property tests assert behaviour, not speed: hypothesis's default 200 ms deadline per example
# fails them on a busy machine (a sweep running beside the tests), so it is off.
settings.register_profile("buzzpy", deadline=None)
settings.load_profile("buzzpy")


def shared_dir() -> Path | None:
    """``$BUZZPY_SHARED`` or ``../shared`` beside the project; None when absent."""
    candidates = [os.environ.get("BUZZPY_SHARED"), REPO.parent / "shared"]
    for c in candidates:
        if c and Path(c, "conformance").is_dir():
            return Path(c)
    return None


SHARED = shared_dir()
CONFORMANCE = SHARED / "conformance" if SHARED else None
NO_SHARED = "the shared conformance material (../shared or $BUZZPY_SHARED) is not present"


@pytest.fixture
def run_buzz():
    """Run Buzz source on one robot; return (log lines, error or None)."""
    from buzzpy.errors import BuzzError
    from buzzpy.vm.api import VM

    def run(source: str, file: str = "snippet.bzz", **vm_args):
        lines: list[str] = []
        vm = VM(output=lines.append, **vm_args)
        try:
            vm.load_source(source, file)
            vm.run_script()
        except BuzzError as err:
            return lines, err
        return lines, None

    return run
