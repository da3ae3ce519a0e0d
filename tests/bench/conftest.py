"""Fixtures of the benchmark-harness tests (helpers live in ``bench_helpers``)."""

import pytest
from bench_helpers import write_config


@pytest.fixture(autouse=True)
def _registry_restored(forget_test_doubles: None) -> None:
    """Every harness test leaves the planner registry as it found it (tests/conftest.py)."""


__all__ = ["write_config"]
