"""Fixtures of the benchmark-harness tests (helpers live in ``bench_helpers``)."""

from bench_fixtures import forget_test_doubles
from bench_helpers import write_config

__all__ = ["forget_test_doubles", "write_config"]
