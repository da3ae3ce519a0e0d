"""Benchmark harness: sweep configs, isolated runs, executors, the results store, reports."""
