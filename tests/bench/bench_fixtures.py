"""Fixtures of the benchmark-harness tests."""

from __future__ import annotations

import sys
from collections.abc import Iterator

import pytest

FAKES = "rearrange.bench.fakes"


@pytest.fixture(autouse=True)
def forget_test_doubles() -> Iterator[None]:
    """Leave the planner registry as it was: a sweep checked in this process imports the
    harness's test doubles (``imports = ["rearrange.bench.fakes"]``), which would otherwise
    stay registered for every later test of the worker (``planner_names()`` would list them).
    """
    from rearrange.planners.base import _REGISTRY

    before = dict(_REGISTRY)
    imported = FAKES in sys.modules
    yield
    _REGISTRY.clear()
    _REGISTRY.update(before)
    if not imported:
        sys.modules.pop(FAKES, None)
