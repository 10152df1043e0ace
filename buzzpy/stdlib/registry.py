"""The order in which the built-ins are registered (REFERENCE §8.3).

The order is observable: it decides native function ids (``log(log)`` prints
``[c-closure @65]``) and the ids of the names, hence the iteration order of
tables keyed by them.
"""
from __future__ import annotations

from buzzpy.stdlib import base, iolib, mathlib, neighborslib, stigmergylib, stringlib, swarmlib

DEFAULT_LIBRARIES = [
    neighborslib.install,
    base.install_id,
    base.install,
    stigmergylib.install,
    swarmlib.install,
    mathlib.install,
    iolib.install,
    stringlib.install,
    base.install_log,
]
