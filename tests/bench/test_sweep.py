"""Whole sweeps: every row stored as it ends, a killed sweep finished by --resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bench_helpers import planner_block

from rearrange.bench.config import load_config
from rearrange.bench.store import ResultStore
from rearrange.bench.sweep import run_sweep

PLANNERS = planner_block("bench_echo") + planner_block("bench_crash") + planner_block("bench_slow")


def test_sweep_goes_on_past_failures_and_exports(write_config, tmp_path):
    cfg = load_config(write_config(PLANNERS))
    res = run_sweep(cfg, tmp_path / "out", jobs=2, progress=False)
    assert res.total == 4 * 3 and len(res.rows) == 12 and res.skipped == 0
    by = {}
    for r in res.rows:
        by.setdefault(r["planner"], set()).add(r["status"])
    assert by == {"bench_echo": {"solved"}, "bench_crash": {"crashed"}, "bench_slow": {"timeout"}}
    assert {p.name for p in res.exports} == {"runs.csv", "runs.parquet", "ompl.db"}
    stored = json.loads((tmp_path / "out" / "config.json").read_text())
    assert stored["name"] == "t" and stored["planners"][1]["name"] == "bench_crash"


def test_resume_runs_only_what_is_missing(write_config, tmp_path):
    cfg = load_config(write_config(PLANNERS))
    out = tmp_path / "out"
    first = run_sweep(cfg, out, jobs=2, progress=False)
    lines = (out / "runs.jsonl").read_text().splitlines()
    (out / "runs.jsonl").write_text("\n".join(lines[:5]) + "\n" + lines[5][:20])  # torn tail
    again = run_sweep(cfg, out, jobs=2, progress=False, resume=True)
    assert again.skipped == 5 and len(again.rows) == 7
    keys = [r["run_key"] for r in ResultStore(out).rows()]
    assert sorted(keys) == sorted(r["run_key"] for r in first.rows)
    done = run_sweep(cfg, out, jobs=2, progress=False, resume=True)
    assert done.skipped == 12 and done.rows == []


@pytest.mark.slow
def test_killed_sweep_is_finished_by_resume(write_config, tmp_path):
    """SIGKILL the whole `rearrange bench` process mid-sweep; --resume completes it."""
    header = 'name = "t"\ntime_limit = 0.3\ngrace = 0.3\n'
    instances = "[[instances]]\nobjects = [3]\ndensity = [0.1]\ncount = 8\n"
    path = write_config(planner_block("bench_slow"), instances=instances, header=header)
    out = tmp_path / "out"
    exe = Path(sys.executable).parent / "rearrange"
    cmd = [str(exe), "bench", str(path), "-o", str(out), "--jobs", "1", "--no-progress"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if runs.exists() and len(runs.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(10)
    n_before = len(ResultStore(out).rows())
    assert 2 <= n_before < 8
    res = run_sweep(load_config(path), out, jobs=2, progress=False, resume=True)
    assert res.skipped == n_before and len(res.rows) == 8 - n_before
    keys = [r["run_key"] for r in ResultStore(out).rows()]
    assert len(keys) == len(set(keys)) == 8
