"""What a REPL console evaluates in: one VM, or one robot of a running swarm.

A target gives the console ``vm()`` (where entries run), ``builtin_names()`` (globals that
are not the script's), ``after_entry()`` and ``reset()``.
"""
from __future__ import annotations

from functools import lru_cache

from buzzpy.compiler.driver import compile_file, compile_source
from buzzpy.vm.api import VM


@lru_cache(maxsize=1)
def _builtins() -> frozenset[str]:
    vm = VM(output=lambda s: None)
    vm.load(compile_source("", "<builtins>"))
    return frozenset(vm.globals)


class SingleVM:
    """A VM of its own (robot 1 by default), optionally with a script's top-level code run."""

    def __init__(self, script: str | None = None, output=print, robot_id: int = 1):
        self.script, self.output, self.robot_id = script, output, robot_id
        self._vm = self._fresh()

    def _fresh(self) -> VM:
        vm = VM(robot_id=self.robot_id, output=self.output, allow_io=True)
        if self.script:
            vm.load(compile_file(self.script))
        else:
            vm.load(compile_source("", "<repl>"))
        vm.run_script()
        return vm

    def vm(self) -> VM:
        return self._vm

    def builtin_names(self) -> frozenset[str]:
        return _builtins() | {"id"}

    def after_entry(self) -> None:
        pass

    def paused_frame(self) -> None:
        return None      # a lone VM is never stopped inside a call

    def reset(self) -> None:
        self._vm = self._fresh()
