"""One isolated benchmark run: (instance, planner, parameters, seed) in its own process.

Why a process per run: a planner that hangs past its deadline, crashes the interpreter or
allocates without bound must not take the sweep down.  The parent supervises the child
(whose side is :mod:`rearrange.bench.child`):

* the child gets the cooperative deadline (``time_limit``) through the solver;
* ``grace`` seconds after it, the parent kills the child (status ``killed``);
* the memory limit is enforced by the operating system (``RLIMIT_AS`` set in the child, as
  MiB of address space on top of the interpreter's own): a ``MemoryError`` -> ``out_of_memory``,
  and a child that dies while its address space is near the limit -> ``out_of_memory``;
* any other death without a result (segfault, ``os._exit``) -> ``crashed``.

A run leads its own process group, and the parent kills the whole group when the run ends,
so subprocesses a planner starts do not outlive it.  Should the parent itself die (even by
``SIGKILL``), the sweep's guardian (:mod:`rearrange.bench.guardian`) kills the groups still
running, and the forkserver, which no run keeps alive, ends.

Children come from a ``forkserver`` (POSIX) that has the package preloaded, so starting a
run costs milliseconds, not an interpreter start-up; ``spawn`` is used where forkserver is not
available.  Output the planner prints goes to ``logs/<run>.log`` in the results folder, at
most ``log_limit`` MiB of it (:mod:`rearrange.bench.logs`).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import multiprocessing
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

from rearrange.bench.child import STARTUP_LIMIT, child_main
from rearrange.bench.guardian import guardian
from rearrange.bench.logs import LogPump
from rearrange.bench.rows import instance_info, outcome_row
from rearrange.bench.task import Task, base_row

#: How often the parent samples the child (memory, liveness), seconds.
POLL = 0.02
#: A child that died with its extra address space above this share of the limit ran out of it.
OOM_SHARE = 0.75

_CTX_LOCK = threading.Lock()
_CTX: Any = None
#: Set by :func:`cancel_all`: supervisors kill their children and return no row.
_CANCEL = threading.Event()


def cancel_all() -> None:
    """Stop every run in flight in this process (their rows are not recorded)."""
    _CANCEL.set()


def reset_cancel() -> None:
    """Allow runs again after :func:`cancel_all`."""
    _CANCEL.clear()


def run_isolated(task: Task, log_dir: str | Path | None = None) -> dict[str, Any] | None:
    """Run ``task`` in a child process under its limits and return its tidy row.

    Never raises for anything the planner does; the row's ``status`` says what happened.
    Returns ``None`` only when the run was cancelled (:func:`cancel_all`).
    """
    if _CANCEL.is_set():
        return None
    row = base_row(task)
    row["started_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    ctx = _context()
    recv, send = ctx.Pipe(duplex=False)
    pump = log_send = None
    if log_dir is not None:
        Path(log_dir).mkdir(parents=True, exist_ok=True)
        log_recv, log_send = ctx.Pipe(duplex=False)
        limit = int(task.log_limit * 2**20)
        pump = LogPump(os.dup(log_recv.fileno()), Path(log_dir) / f"{task.slug}.log", limit)
        log_recv.close()
    proc = ctx.Process(target=child_main, args=(task, send, log_send), daemon=True)
    t0 = time.perf_counter()
    proc.start()
    guardian().watch(proc.pid)
    send.close()
    if log_send is not None:
        log_send.close()
    try:
        outcome = _supervise(task, proc, recv, t0)
    finally:
        _end_group(proc)
        recv.close()
        if pump is not None:
            pump.close()
    if outcome is None:
        return None
    row.update(outcome)
    row["wall_seconds"] = round(time.perf_counter() - t0, 6)
    if pump is not None:
        _tidy_log(pump, row)
    return row


# ---------------------------------------------------------------------- the parent side
def _supervise(task: Task, proc: Any, recv: Any, t0: float) -> dict[str, Any] | None:
    import psutil

    info: dict[str, Any] = {}
    result: dict[str, Any] | None = None
    started: float | None = None
    vm_base = vm_limit = None
    peak_rss = 0
    peak_vm_extra = 0
    ps = None
    with contextlib.suppress(psutil.Error, ValueError):
        ps = psutil.Process(proc.pid)
    while True:
        try:
            if recv.poll(POLL):
                kind, payload = recv.recv()
                if kind == "started":
                    started = time.perf_counter()
                    info.update(payload.get("instance", {}))
                    vm_base, vm_limit = payload.get("vm_base"), payload.get("vm_limit")
                elif kind == "result":
                    result = payload
                    break
        except (EOFError, OSError):  # the child closed its end: it has ended
            proc.join(1.0)
            break
        if ps is not None:
            try:
                mem = ps.memory_info()
                peak_rss = max(peak_rss, mem.rss)
                if vm_base is not None:
                    peak_vm_extra = max(peak_vm_extra, mem.vms - vm_base)
            except (psutil.Error, OSError):
                ps = None
        if _CANCEL.is_set():
            _kill(proc)
            return None
        now = time.perf_counter()
        limit = t0 + STARTUP_LIMIT if started is None else started + task.time_limit + task.grace
        if now > limit:
            _kill(proc)
            info.update(status="killed", time=round(now - (started or t0), 6))
            info["message"] = (
                f"still running {task.grace:g} s after its {task.time_limit:g} s deadline"
                if started is not None
                else f"did not start within {STARTUP_LIMIT:g} s"
            )
            info["peak_memory_mib"] = round(peak_rss / 2**20, 3)
            return info
        if not proc.is_alive() and not recv.poll(0):
            proc.join(1.0)
            break
    proc.join(5.0)
    if proc.is_alive():  # sent its row but does not exit: tidy up
        _kill(proc)
    extra_limit = None if vm_limit is None or vm_base is None else vm_limit - vm_base
    near_limit = bool(extra_limit) and peak_vm_extra >= OOM_SHARE * extra_limit  # type: ignore[operator]
    if result is not None:
        info.update(result)
        if info.get("status") == "error" and near_limit:  # a MemoryError the solver caught
            info["status"] = "out_of_memory"
        return info
    # died without a row
    code = proc.exitcode
    info["time"] = round(time.perf_counter() - (started or t0), 6)
    info["peak_memory_mib"] = round(peak_rss / 2**20, 3)
    how = _describe_exit(code)
    if near_limit:
        info["status"] = "out_of_memory"
        info["message"] = f"died ({how}) at {peak_vm_extra / 2**20:.0f} MiB of its memory limit"
    else:
        info["status"] = "crashed"
        info["message"] = f"the run's process died ({how})"
    return info


def _kill(proc: Any) -> None:
    """Kill the run and every process of its group, and wait for it."""
    _kill_group(proc.pid)
    with contextlib.suppress(Exception):
        proc.kill()
    proc.join(5.0)


def _end_group(proc: Any) -> None:
    """After the run: kill what its planner left running in its group; tell the guardian."""
    _kill_group(proc.pid)
    guardian().release(proc.pid)


def _kill_group(pgid: int | None) -> None:
    if pgid is None or pgid <= 1:
        return
    with contextlib.suppress(OSError, AttributeError):
        os.killpg(pgid, signal.SIGKILL)


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "unknown exit"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


def _tidy_log(pump: LogPump, row: dict[str, Any]) -> None:
    p = pump.path
    if not p.exists():
        return
    row["log"] = p.name
    if pump.cut_bytes:
        row["log_cut_bytes"] = pump.cut_bytes
    if row.get("status") in ("crashed", "error", "out_of_memory") and not row.get("message"):
        with contextlib.suppress(OSError):
            lines = p.read_text(errors="replace").strip().splitlines()
            if lines:
                row["message"] = lines[-1][:300]


def _context() -> Any:
    """The multiprocessing context for runs: forkserver with the package preloaded."""
    global _CTX
    with _CTX_LOCK:
        if _CTX is None:
            methods = multiprocessing.get_all_start_methods()
            if "forkserver" in methods:
                ctx = multiprocessing.get_context("forkserver")
                ctx.set_forkserver_preload(["rearrange.bench._preload"])
            else:  # pragma: no cover - Windows
                ctx = multiprocessing.get_context("spawn")
            _CTX = ctx
        return _CTX


__all__ = [
    "Task",
    "base_row",
    "cancel_all",
    "instance_info",
    "outcome_row",
    "reset_cancel",
    "run_isolated",
]
