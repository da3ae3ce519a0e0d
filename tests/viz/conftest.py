"""Shared fixtures for picture tests: the built-in example instances and plan."""

from __future__ import annotations

import pytest

from rearrange import examples
from rearrange.instance import Instance
from rearrange.plan import Plan, load_plan


@pytest.fixture
def swap() -> Instance:
    return examples.load("swap-and-shift")


@pytest.fixture
def lroom() -> Instance:
    return examples.load("l-with-post")


@pytest.fixture
def swap_plan() -> Plan:
    return load_plan(examples.path("swap-and-shift", "plan"))
