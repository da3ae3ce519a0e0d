"""One isolated benchmark run: (instance, planner, parameters, seed) in its own process.

Why a process per run: a planner that hangs past its deadline, crashes the interpreter or
allocates without bound must not take the sweep down.  The parent supervises the child:

* the child gets the cooperative deadline (``time_limit``) through the solver;
* ``grace`` seconds after it, the parent kills the child (status ``killed``);
* the memory limit is enforced by the operating system (``RLIMIT_AS`` set in the child, as
  MiB of address space on top of the interpreter's own): a ``MemoryError`` -> ``out_of_memory``,
  and a child that dies while its address space is near the limit -> ``out_of_memory``;
* any other death without a result (segfault, ``os._exit``) -> ``crashed``.

Children come from a ``forkserver`` (POSIX) that has the package preloaded, so starting a
run costs milliseconds, not an interpreter start-up; ``spawn`` is used where forkserver is not
available.  Output the planner prints goes to ``logs/<run>.log`` in the results folder.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import importlib
import json
import math
import multiprocessing
import os
import platform
import signal
import socket
import sys
import threading
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

#: Seconds a child may take to import its modules and build its instance before it starts.
STARTUP_LIMIT = 120.0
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


@dataclass(frozen=True)
class Task:
    """Everything one run needs; picklable, so it travels to a process or a Ray worker."""

    experiment: str
    instance: dict[str, Any]
    planner: str
    label: str
    params: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    time_limit: float = 30.0
    grace: float = 2.0
    memory_limit: float | None = None
    n_buffers: int | None = None
    imports: tuple[str, ...] = ()
    solver: str = "rearrange.pipeline:solve_outcome"

    @property
    def key(self) -> str:
        """Identifies the run within its experiment (what ``--resume`` skips)."""
        return f"{self.instance['id']}|{self.label}|{self.seed}"

    @property
    def slug(self) -> str:
        """A file-name-safe name for the run's log."""
        digest = hashlib.sha1(self.key.encode()).hexdigest()[:10]
        safe = "".join(c if c.isalnum() or c in "-._" else "_" for c in self.key)[:80]
        return f"{safe}-{digest}"


def base_row(task: Task) -> dict[str, Any]:
    """The columns known before the run (identity, parameters, provenance)."""
    from rearrange import __version__

    spec = task.instance
    return {
        "experiment": task.experiment,
        "run_key": task.key,
        "instance_id": spec["id"],
        "instance_source": spec.get("path", "generated"),
        "instance_seed": spec.get("seed"),
        "n_objects": spec.get("n_objects"),
        "density": spec.get("density"),
        "width": spec.get("width"),
        "height": spec.get("height"),
        "instance_buffers": spec.get("buffers"),
        "planner": task.label,
        "planner_name": task.planner,
        "planner_params": json.dumps(task.params, sort_keys=True),
        "n_buffers": task.n_buffers,
        "seed": task.seed,
        "time_limit": task.time_limit,
        "memory_limit": task.memory_limit,
        "host": socket.gethostname(),
        "version": __version__,
        "python": platform.python_version(),
    }


def run_isolated(task: Task, log_dir: str | Path | None = None) -> dict[str, Any] | None:
    """Run ``task`` in a child process under its limits and return its tidy row.

    Never raises for anything the planner does; the row's ``status`` says what happened.
    Returns ``None`` only when the run was cancelled (:func:`cancel_all`).
    """
    if _CANCEL.is_set():
        return None
    row = base_row(task)
    row["started_at"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    log_path = None
    if log_dir is not None:
        Path(log_dir).mkdir(parents=True, exist_ok=True)
        log_path = str(Path(log_dir) / f"{task.slug}.log")
    ctx = _context()
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child_main, args=(task, send, log_path), daemon=True)
    t0 = time.perf_counter()
    proc.start()
    send.close()
    outcome = _supervise(task, proc, recv, t0)
    if outcome is None:
        recv.close()
        return None
    row.update(outcome)
    row["wall_seconds"] = round(time.perf_counter() - t0, 6)
    recv.close()
    if log_path is not None:
        _tidy_log(log_path, row)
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
    if result is not None:
        info.update(result)
        return info
    # died without a row
    code = proc.exitcode
    info["time"] = round(time.perf_counter() - (started or t0), 6)
    info["peak_memory_mib"] = round(peak_rss / 2**20, 3)
    extra_limit = None if vm_limit is None or vm_base is None else vm_limit - vm_base
    how = _describe_exit(code)
    if extra_limit and peak_vm_extra >= OOM_SHARE * extra_limit:
        info["status"] = "out_of_memory"
        info["message"] = f"died ({how}) at {peak_vm_extra / 2**20:.0f} MiB of its memory limit"
    else:
        info["status"] = "crashed"
        info["message"] = f"the run's process died ({how})"
    return info


def _kill(proc: Any) -> None:
    with contextlib.suppress(Exception):
        proc.kill()
    proc.join(5.0)


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "unknown exit"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


def _tidy_log(log_path: str, row: dict[str, Any]) -> None:
    p = Path(log_path)
    with contextlib.suppress(OSError):
        if p.stat().st_size == 0:
            p.unlink()
            return
        row["log"] = p.name
        if row.get("status") in ("crashed", "error", "out_of_memory") and not row.get("message"):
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


# ---------------------------------------------------------------------- the child side
def _child_main(task: Task, conn: Any, log_path: str | None) -> None:
    """Body of the run's process: limits, instance, solve, measure, send one row."""
    if log_path is not None:
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    with contextlib.suppress(Exception):  # the parent's Ctrl-C is the parent's business
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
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
        instance = _build_instance(task.instance)
    except Exception as err:
        from rearrange.bench import _preload

        if _preload.is_generation_error(err):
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
    out.setdefault("time", wall)
    if out.get("time") is None:
        out["time"] = wall
    return out


def _capabilities(planner: str) -> dict[str, Any]:
    """The planner's declared promises, so a report can tell a proof from giving up."""
    try:
        from rearrange.planners import get_planner

        caps = get_planner(planner).capabilities
    except Exception:
        return {}
    return {"planner_complete": bool(caps.complete), "planner_optimal": bool(caps.optimal)}


def _die_with_parent() -> None:
    """Linux: the run dies with the process that forked it (no orphaned runs)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _watchdog(seconds: float) -> None:
    """A last resort should the supervisor be gone: end the process after ``seconds``."""

    def bite() -> None:
        time.sleep(seconds)
        os._exit(124)

    threading.Thread(target=bite, daemon=True, name="bench-watchdog").start()


def _build_instance(spec: dict[str, Any]) -> Any:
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


def instance_info(instance: Any, spec: dict[str, Any]) -> dict[str, Any]:
    """Columns describing the instance: content hash, size, radius, density."""
    text = json.dumps(instance.to_json_dict(), sort_keys=True, separators=(",", ":"))
    area = float(instance.workspace_polygon.area)
    density = instance.n * math.pi * instance.radius**2 / area if area > 0 else None
    x0, y0, x1, y1 = instance.workspace_polygon.bounds
    info = {
        "instance_hash": hashlib.sha256(text.encode()).hexdigest()[:16],
        "n_objects": instance.n,
        "radius": instance.radius,
        "measured_density": None if density is None else round(density, 6),
        "instance_buffers": len(instance.buffers),
    }
    if spec["kind"] == "file":
        info.update(density=info["measured_density"], width=x1 - x0, height=y1 - y0)
    return info


def outcome_row(outcome: Any, n_objects: int) -> dict[str, Any]:
    """Turn a :class:`~rearrange.pipeline.SolveOutcome` into result columns."""
    plan = getattr(outcome, "plan", None)
    result = getattr(outcome, "result", None)
    report = getattr(outcome, "report", None)
    stats: dict[str, Any] = {}
    if result is not None and getattr(result, "stats", None):
        stats.update(result.stats)
    if plan is not None and getattr(plan, "stats", None):
        stats.update(plan.stats)
    status = getattr(plan, "status", None) or getattr(result, "status", None) or "error"
    status = str(getattr(status, "value", status))
    row: dict[str, Any] = {"status": status}
    if report is not None:
        row["checked"] = bool(getattr(report, "valid", False))
        if status == "solved" and not row["checked"]:
            row["status"] = "invalid"
            summary = getattr(report, "summary", None)
            row["message"] = summary() if callable(summary) else "the exact checker rejected it"
        if status == "solved":
            row["transfers"] = getattr(report, "transfers", None)
            row["buffers_used"] = getattr(report, "buffers_used", None)
    msg = getattr(result, "message", "") or ""
    if msg and "message" not in row:
        row["message"] = str(msg).splitlines()[0][:300]
    for col, keys in _STAT_KEYS.items():
        if row.get(col) is None:
            for k in keys:
                if stats.get(k) is not None:
                    row[col] = _plain(stats[k])
                    break
    if row.get("transfers") is None and status == "solved" and plan is not None:
        moves = getattr(plan, "moves", None)
        if moves is not None:
            row["transfers"] = len(moves)
    if row.get("transfers") is not None and row["status"] == "solved":
        row["additional_actions"] = int(row["transfers"]) - n_objects
    extra = {k: _plain(v) for k, v in stats.items() if k not in _KNOWN_STATS and _scalar(v)}
    if extra:
        row["stats"] = json.dumps(extra, sort_keys=True, default=str)
    return row


_STAT_KEYS = {
    "time": ("time",),
    "graph_seconds": ("graph_seconds",),
    "planning_seconds": ("planning_seconds",),
    "path_seconds": ("path_seconds",),
    "nodes": ("nodes", "nodes_expanded"),
    "transfers": ("transfers",),
    "buffers_used": ("buffers_used", "buffers"),
    "faces": ("faces",),
}
_KNOWN_STATS = {k for keys in _STAT_KEYS.values() for k in keys} | {"seed", "params"}


def _scalar(v: Any) -> bool:
    return isinstance(v, str | int | float | bool) or v is None


def _plain(v: Any) -> Any:
    if hasattr(v, "item") and callable(v.item):  # numpy scalars
        with contextlib.suppress(Exception):
            return v.item()
    return v


def _resolve(path: str) -> Any:
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def _since(t0: float) -> float:
    return round(time.perf_counter() - t0, 6)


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


__all__ = [
    "Task",
    "asdict",
    "base_row",
    "cancel_all",
    "instance_info",
    "outcome_row",
    "run_isolated",
]
