"""The run's own process: limits, the instance, the solver, and one row sent to the parent.

The process is started by the forkserver (see :mod:`rearrange.bench.runner`).  Before any
planner code runs it makes itself a process-group leader (so the supervisor and the sweep's
guardian can kill it together with every subprocess a planner starts), lets go of the
forkserver's "alive" pipe (so the forkserver ends when the sweep does), and asks the kernel
for ``SIGKILL`` when the forkserver, its parent, ends.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys
import threading
import time
import traceback
from typing import Any

from rearrange.bench.rows import instance_info, outcome_row
from rearrange.bench.task import Task

#: Seconds a child may take to import its modules and build its instance before it starts.
STARTUP_LIMIT = 120.0


def child_main(task: Task, conn: Any, log_fd: Any) -> None:
    """Body of the run's process: limits, instance, solve, measure, send one row.

    ``log_fd`` is the write end of the parent's log pipe (a connection whose file descriptor
    becomes the run's stdout and stderr), or ``None`` to keep the parent's streams.
    """
    _own_process_group()
    _release_forkserver()
    _die_with_parent()
    if log_fd is not None:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(log_fd.fileno(), 1)
        os.dup2(log_fd.fileno(), 2)
        log_fd.close()
    with contextlib.suppress(Exception):  # the parent's Ctrl-C is the parent's business
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    _watchdog(task.time_limit + task.grace + STARTUP_LIMIT)
    vm_base, vm_limit = _limit_memory(task.memory_limit)
    try:
        row = _child_run(task, conn, vm_base, vm_limit)
    except MemoryError:
        row = {"status": "out_of_memory", "message": "MemoryError"}
    except BaseException as err:  # a harness bug must still become a row
        row = {"status": "error", "message": f"{type(err).__name__}: {err}"[:300]}
        traceback.print_exc()
    row["peak_memory_mib"] = _peak_rss_mib()
    try:
        conn.send(("result", row))
    finally:
        conn.close()
        sys.stdout.flush()
        sys.stderr.flush()


def _child_run(task: Task, conn: Any, vm_base: int | None, vm_limit: int | None) -> dict:
    for module in task.imports:
        importlib.import_module(module)
    t_gen = time.perf_counter()
    try:
        instance = build_instance(task.instance)
    except Exception as err:
        if is_generation_error(err):
            conn.send(("started", {"vm_base": vm_base, "vm_limit": vm_limit}))
            return {
                "status": "generation_failed",
                "message": str(err).splitlines()[0][:300] if str(err) else type(err).__name__,
                "generation_seconds": round(time.perf_counter() - t_gen, 6),
            }
        raise
    info = instance_info(instance, task.instance)
    info["generation_seconds"] = round(time.perf_counter() - t_gen, 6)
    conn.send(("started", {"instance": info, "vm_base": vm_base, "vm_limit": vm_limit}))
    solve = _resolve(task.solver)
    t0 = time.perf_counter()
    try:
        outcome = solve(
            instance,
            task.planner,
            dict(task.params),
            time_limit=task.time_limit,
            seed=task.seed,
            n_buffers=task.n_buffers,
        )
    except MemoryError:
        return {"status": "out_of_memory", "message": "MemoryError", "time": _since(t0)}
    except Exception as err:
        traceback.print_exc()
        msg = f"{type(err).__name__}: {err}".splitlines()[0][:300]
        return {"status": "error", "message": msg, "time": _since(t0)}
    wall = _since(t0)
    out = outcome_row(outcome, instance.n)
    out.update(_capabilities(task.planner))
    if out.get("time") is None:
        out["time"] = wall
    return out


def build_instance(spec: dict[str, Any]) -> Any:
    """The instance a task names: a file's text (or path), or a seeded generation."""
    if spec["kind"] == "file":
        from rearrange.instance import InstanceError, decode_json, load_instance, parse_instance

        if "text" not in spec:
            return load_instance(spec["path"])
        try:
            return parse_instance(decode_json(spec["text"], spec["path"]))
        except InstanceError as err:
            raise InstanceError(f"{spec['path']}: {err}") from None
    from rearrange.generation import generate_instance

    return generate_instance(
        spec["n_objects"],
        spec["density"],
        width=spec["width"],
        height=spec["height"],
        n_buffers=spec["buffers"],
        seed=spec["seed"],
    )


def is_generation_error(err: BaseException) -> bool:
    """Whether ``err`` says that instance generation failed (no room for the discs)."""
    try:
        from rearrange.generation import GenerationError
    except ImportError:
        return False
    return isinstance(err, GenerationError)


def _capabilities(planner: str) -> dict[str, Any]:
    """The planner's declared promises, so a report can tell a proof from giving up."""
    try:
        from rearrange.planners import get_planner

        caps = get_planner(planner).capabilities
    except Exception:
        return {}
    return {"planner_complete": bool(caps.complete), "planner_optimal": bool(caps.optimal)}


# ---------------------------------------------------------------------- process hygiene
def _own_process_group() -> None:
    """Lead a new process group: killing the group kills the planner's subprocesses too."""
    with contextlib.suppress(AttributeError, OSError):
        os.setpgid(0, 0)


def _release_forkserver() -> None:
    """Close this process's copy of the forkserver's "alive" pipe.

    Every process the forkserver forks inherits the pipe's write end, and the forkserver
    ends only when all copies are closed, so a run left holding it keeps the forkserver (its
    parent) alive, and the forkserver keeps the run alive: both outlive a killed sweep.
    """
    with contextlib.suppress(Exception):
        from multiprocessing import forkserver

        server = forkserver._forkserver  # type: ignore[attr-defined]
        fd = getattr(server, "_forkserver_alive_fd", None)
        if fd is not None:
            os.close(fd)
            server._forkserver_alive_fd = None
            server._forkserver_address = None  # a nested pool starts its own forkserver


def _die_with_parent() -> None:
    """Linux: the run dies when its parent (the forkserver) ends (``PR_SET_PDEATHSIG``)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
            if os.getppid() == 1:  # the parent ended before the request: end now
                os._exit(1)


def _watchdog(seconds: float) -> None:
    """A last resort should the supervisor be gone: end the process after ``seconds``."""

    def bite() -> None:
        time.sleep(seconds)
        os._exit(124)

    threading.Thread(target=bite, daemon=True, name="bench-watchdog").start()


def _limit_memory(limit_mib: float | None) -> tuple[int | None, int | None]:
    """Cap the address space at the current size plus ``limit_mib`` MiB (POSIX only)."""
    try:
        import resource

        import psutil
    except ImportError:  # pragma: no cover - Windows
        return None, None
    base = psutil.Process().memory_info().vms
    if limit_mib is None:
        return base, None
    cap = int(base + limit_mib * 2**20)
    with contextlib.suppress(ValueError, OSError):
        _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            cap = min(cap, hard)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    return base, cap


def _peak_rss_mib() -> float | None:
    try:
        import resource
    except ImportError:  # pragma: no cover
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    scale = 1 if sys.platform == "darwin" else 1024  # bytes on macOS, KiB on Linux
    return round(peak * scale / 2**20, 3)


def _resolve(path: str) -> Any:
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def _since(t0: float) -> float:
    return round(time.perf_counter() - t0, 6)
