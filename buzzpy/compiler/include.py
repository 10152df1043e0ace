"""Resolving ``include "file"``: where to look, and splicing the included AST in.

Lookup order: the including file's folder, the current directory, each entry
of ``BUZZ_INCLUDE_PATH`` (colon-separated), then buzzpy's bundled library
(``vec2.bzz``, ``table.bzz``, ...). A file already being included (a cycle) is
skipped; a file included twice in sequence is included twice, as in the
reference.
"""
from __future__ import annotations

import os
from importlib import resources
from typing import Callable

from buzzpy.errors import CompileError
from buzzpy.compiler import ast


def bundled_library_dir() -> str:
    return str(resources.files("buzzpy.stdlib").joinpath("bzz"))


def search_path(including_file: str) -> list[str]:
    folders = [os.path.dirname(including_file) or ".", "."]
    folders += [p for p in os.environ.get("BUZZ_INCLUDE_PATH", "").split(":") if p]
    folders.append(bundled_library_dir())
    return folders


def find_include(name: str, including_file: str) -> str | None:
    if os.path.isabs(name):
        return name if os.path.isfile(name) else None
    for folder in search_path(including_file):
        candidate = os.path.normpath(os.path.join(folder, name))
        if os.path.isfile(candidate):
            return candidate
    return None


def resolve_includes(script: ast.Script, parse_file: Callable[[str], ast.Script],
                     error: Callable[[str, object], CompileError], stack: tuple[str, ...] = ()) -> None:
    """Fill every Include node of ``script`` (recursively) with the included statements."""
    stack = stack + (os.path.realpath(script.file),)

    def visit(body: list) -> None:
        for stmt in body:
            if isinstance(stmt, ast.Include):
                path = find_include(stmt.path, script.file)
                if path is None:
                    raise error(f"Can't find file '{stmt.path}' to include", stmt.span)
                if os.path.realpath(path) in stack:
                    continue  # a cycle: the reference skips files being included
                included = parse_file(path)
                resolve_includes(included, parse_file, error, stack)
                stmt.body = included.body
            elif isinstance(stmt, (ast.If,)):
                visit(stmt.then.body)
                if stmt.orelse is not None:
                    visit(stmt.orelse.body)
            elif isinstance(stmt, (ast.While, ast.For)):
                visit(stmt.body.body)
            elif isinstance(stmt, ast.FunctionDef):
                visit(stmt.body.body)

    visit(script.body)
