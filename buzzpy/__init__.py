"""buzzpy: the Buzz swarm programming language in Python.

The facade below is resolved lazily so that ``import buzzpy`` stays cheap and a
robot that only runs precompiled bytecode never imports the compiler (and lark).
"""
from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["VM", "compile_source", "compile_file", "BuzzError", "CompileError", "BuzzRuntimeError"]


def __getattr__(name: str):
    if name == "VM":
        from buzzpy.vm.api import VM
        return VM
    if name in ("compile_source", "compile_file"):
        from buzzpy.compiler import driver
        return getattr(driver, name)
    if name in ("BuzzError", "CompileError", "BuzzRuntimeError"):
        from buzzpy import errors
        return getattr(errors, name)
    raise AttributeError(f"module 'buzzpy' has no attribute {name!r}")
