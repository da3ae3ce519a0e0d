"""Modules the run forkserver imports once, so that each run starts in milliseconds.

Anything missing (a pipeline module not written yet) is skipped: the run imports it itself
and reports the failure as its row.
"""

from __future__ import annotations

import contextlib
import importlib

import rearrange.bench.runner
import rearrange.planners  # noqa: F401

for _name in ("rearrange.planners.run", "rearrange.generation", "rearrange.check"):
    with contextlib.suppress(Exception):
        importlib.import_module(_name)


def is_generation_error(err: BaseException) -> bool:
    """Whether ``err`` says that instance generation failed (no room for the discs)."""
    try:
        from rearrange.generation import GenerationError
    except ImportError:
        return False
    return isinstance(err, GenerationError)
