"""Which code made a result: buzzpy's version, a fingerprint of its sources, and one of the
mission program.

A sweep's results file grows over weeks (it resumes, and several machines may add to it),
while the mission and the simulator change. Rows made by different code must be told apart
before they are averaged together; the version number alone does not change with every
edit, so the fingerprint hashes the sources themselves.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
from functools import lru_cache
from typing import TYPE_CHECKING

import buzzpy

if TYPE_CHECKING:
    from buzzpy.bytecode.program import Program

FINGERPRINT_CHARS = 12
# the parts whose code decides a simulated run's result (the hardware layer does not)
PACKAGES = ("buzzpy", "buzzpy.sim")


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hash of every Python source of buzzpy and its simulator, the same for a source
    tree, an editable install and a wheel of the same code. Read once per process."""
    digest = hashlib.sha256()
    for name, path in _sources():
        digest.update(name.encode() + b"\0")
        with open(path, "rb") as f:
            digest.update(f.read() + b"\0")
    return digest.hexdigest()[:FINGERPRINT_CHARS]


def program_fingerprint(bytecode: bytes) -> str:
    """A hash of a compiled mission (its ``.bo`` bytes): the script as the robots ran it."""
    return hashlib.sha256(bytecode).hexdigest()[:FINGERPRINT_CHARS]


def _sources() -> list[tuple[str, str]]:
    """(name inside its package, file path) of each source, sorted by name."""
    roots = {name: _package_folder(name) for name in PACKAGES}
    nested = {os.path.realpath(p) for p in roots.values() if p}   # a subpackage is walked once, as itself
    found = []
    for package, root in roots.items():
        if root is None:
            continue
        for folder, dirs, files in os.walk(root):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__"
                             and os.path.realpath(os.path.join(folder, d)) not in nested
                             and not (folder == root and package == "buzzpy" and d == "hal"))
            for file in files:
                if file.endswith(".py"):
                    path = os.path.join(folder, file)
                    found.append((f"{package}/{os.path.relpath(path, root)}", path))
    return sorted(found)


def _package_folder(name: str) -> str | None:
    if name == "buzzpy":
        return os.path.dirname(os.path.abspath(buzzpy.__file__))
    spec = importlib.util.find_spec(name)
    locations = list(spec.submodule_search_locations or []) if spec else []
    return locations[0] if locations else None


def describe(program: Program | None = None) -> dict[str, str | None]:
    """The columns a results row carries about the code that made it: the version, the
    sources' fingerprint and the mission's (None when the program is not known)."""
    return {"buzzpy_version": buzzpy.__version__, "code": code_fingerprint(),
            "program": program_fingerprint(program.to_bo()) if program is not None else None}
