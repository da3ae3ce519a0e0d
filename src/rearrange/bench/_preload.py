"""Modules the run forkserver imports once, so that each run starts in milliseconds.

Anything missing (a pipeline module not written yet) is skipped: the run imports it itself
and reports the failure as its row.
"""

from __future__ import annotations

import contextlib
import importlib

import rearrange.bench.child
import rearrange.planners  # noqa: F401

_MODULES = (
    "scipy.spatial",
    "rearrange.pipeline",
    "rearrange.generation",
    "rearrange.check",
    "rearrange.plan",
    "rearrange.geometry.region_graph",
    "rearrange.geometry.paths",
    "rearrange.realize",
)
for _name in _MODULES:
    with contextlib.suppress(Exception):
        importlib.import_module(_name)


def _warm_up() -> None:
    """One tiny generation pulls in what the pipeline imports lazily (0.5 s per run saved)."""
    with contextlib.suppress(Exception):
        from rearrange.generation import generate_instance

        generate_instance(3, 0.05, seed=0)


_warm_up()
