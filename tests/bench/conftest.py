"""Fixtures of the benchmark-harness tests (helpers live in ``bench_helpers``)."""

from bench_helpers import write_config

__all__ = ["write_config"]
