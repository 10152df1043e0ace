"""A wheel must carry every package and data file (the grammar, the Buzz libraries)."""
from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_every_python_package_is_listed_in_pyproject():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "buzzpy").rglob("__init__.py")}
    assert found - listed == set(), "add these to [tool.setuptools] packages"
    for package, folder in config["package-dir"].items():
        assert (REPO / folder / "__init__.py").exists(), package
