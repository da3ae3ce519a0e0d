"""Executors: the local pool and Ray give the same rows (modulo timing and host)."""

from __future__ import annotations

import pytest
from bench_helpers import planner_block

from rearrange.bench.config import load_config
from rearrange.bench.executors import ExecutorError, LocalExecutor, make_executor
from rearrange.bench.sweep import run_sweep

#: Columns that may differ between two executions of the same run.
VOLATILE = {
    "time",
    "wall_seconds",
    "peak_memory_mib",
    "host",
    "started_at",
    "generation_seconds",
    "log",
    "message",
}


def comparable(rows):
    return sorted(
        (tuple(sorted((k, v) for k, v in r.items() if k not in VOLATILE)) for r in rows),
    )


PLANNERS = (
    planner_block("bench_echo")
    + planner_block("bench_echo", label="echo+1", params="{ extra = 1 }")
    + planner_block("bench_crash")
)


def test_jobs_must_be_positive():
    with pytest.raises(ExecutorError, match="at least 1"):
        LocalExecutor(0)
    with pytest.raises(ExecutorError, match="unknown executor 'dask'"):
        make_executor("dask")
    with pytest.raises(ExecutorError, match="--address is only for --executor ray"):
        make_executor("local", address="1.2.3.4:6379")


@pytest.mark.slow
def test_one_and_two_jobs_give_the_same_rows(write_config, tmp_path):
    cfg = load_config(write_config(PLANNERS))
    a = run_sweep(cfg, tmp_path / "a", jobs=1, progress=False)
    b = run_sweep(cfg, tmp_path / "b", jobs=2, progress=False)
    assert comparable(a.rows) == comparable(b.rows)


@pytest.mark.slow
def test_ray_gives_the_same_rows_as_the_local_pool(write_config, tmp_path):
    import ray

    cfg = load_config(write_config(PLANNERS))
    local = run_sweep(cfg, tmp_path / "local", jobs=2, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = run_sweep(cfg, tmp_path / "ray", executor="ray", progress=False)
    finally:
        ray.shutdown()
    assert len(on_ray.rows) == 12
    assert comparable(local.rows) == comparable(on_ray.rows)
    assert {r["status"] for r in on_ray.rows} == {"solved", "crashed"}


def test_unreachable_ray_cluster_fails_fast():
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ExecutorError, match=f"cannot reach the Ray cluster at 127.0.0.1:{port}"):
        make_executor("ray", address=f"127.0.0.1:{port}")
    with pytest.raises(ExecutorError, match="--address must be HOST:PORT"):
        make_executor("ray", address="nonsense")
