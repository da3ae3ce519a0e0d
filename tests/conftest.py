"""Test-suite settings shared by every test module.

Hypothesis explores new random examples on every run by default, which finds bugs but makes
a red CI run a matter of luck.  ``.ci/run`` sets ``HYPOTHESIS_PROFILE=ci``: the same examples
every run (``derandomize``), no example database; locally the default profile keeps
exploring.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


# ---- the planner registry around tests that import the bench test doubles
FAKES = "rearrange.bench.fakes"


@pytest.fixture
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
