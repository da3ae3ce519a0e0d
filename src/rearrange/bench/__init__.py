"""Benchmark harness: sweep configs, isolated runs, executors, the results store, reports.

>>> from rearrange.bench import load_config, run_sweep   # doctest: +SKIP
>>> run_sweep(load_config("sweep.toml"), "results/")      # doctest: +SKIP
"""

from rearrange.bench.config import (
    BenchConfig,
    ConfigError,
    load_config,
    load_preset,
    parse_config,
)
from rearrange.bench.runner import run_isolated
from rearrange.bench.store import ResultStore, load_results
from rearrange.bench.sweep import SweepResult, run_sweep
from rearrange.bench.task import Task

__all__ = [
    "BenchConfig",
    "ConfigError",
    "ResultStore",
    "SweepResult",
    "Task",
    "load_config",
    "load_preset",
    "load_results",
    "parse_config",
    "run_isolated",
    "run_sweep",
]
