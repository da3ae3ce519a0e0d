"""A run dies with its sweep: no process of a killed ``rearrange bench`` is left behind.

The sweep runs in its own session, its planner (``bench_spawn``) starts a subprocess of its
own and hangs; after the signal, every process of the session (the sweep, the forkserver,
the resource tracker, the guardian, the runs and their subprocesses) must be gone.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from bench_helpers import planner_block

EXE = str(Path(sys.executable).parent / "rearrange")


def session_processes(sid: int) -> list[psutil.Process]:
    """Every live (not zombie) process of session ``sid``."""
    out = []
    for proc in psutil.process_iter():
        try:
            if os.getsid(proc.pid) == sid and proc.status() != psutil.STATUS_ZOMBIE:
                out.append(proc)
        except (OSError, psutil.Error):
            continue
    return out


def wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return predicate()


def spawned_children(sid: int) -> list[psutil.Process]:
    found = []
    for p in session_processes(sid):
        try:
            if "bench_spawn child" in " ".join(p.cmdline()):
                found.append(p)
        except psutil.Error:
            continue
    return found


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_no_process_of_a_killed_sweep_survives(write_config, tmp_path, sig):
    header = 'name = "t"\ntime_limit = 120\ngrace = 60\n'
    instances = "[[instances]]\nobjects = [3]\ndensity = [0.1]\ncount = 4\n"
    path = write_config(planner_block("bench_spawn"), instances=instances, header=header)
    cmd = [EXE, "bench", str(path), "-o", str(tmp_path / "out"), "--jobs", "2", "--no-progress"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
    )
    sid = proc.pid
    try:
        assert wait_for(lambda: len(spawned_children(sid)) >= 2, 90), "runs never started"
        assert len(session_processes(sid)) >= 8  # sweep, server, tracker, guardian, 2 x 2 runs
        proc.send_signal(sig)
        proc.wait(30)
        assert wait_for(lambda: not session_processes(sid), 10), session_processes(sid)
        if sig != signal.SIGKILL:
            err = proc.stderr.read().decode()  # type: ignore[union-attr]
            assert proc.returncode == (143 if sig == signal.SIGTERM else 130)
            assert err.strip().splitlines()[-1].startswith("error: ")
            assert "--resume" in err and "Traceback" not in err
    finally:
        for p in session_processes(sid):
            p.kill()
