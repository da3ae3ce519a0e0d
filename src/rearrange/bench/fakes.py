"""Tiny planners and a stand-in solver for testing the harness itself.

Importing this module registers planners whose behaviour is known in advance:
``bench_echo`` (solves at once), ``bench_sleep`` (ignores its deadline, never returns),
``bench_crash`` (the process dies), ``bench_hog`` (allocates memory without bound),
``bench_raise`` (raises), ``bench_slow`` (polls its deadline, then times out),
``bench_spawn`` (starts a subprocess, then hangs), ``bench_print`` (prints until its
deadline) and ``bench_partial`` (claims a plan that moves one disc only: the checker must
reject it).
Name the module in a config's ``imports`` to use them in a sweep; ``solve`` below runs a
planner on the bare :class:`~rearrange.problem.Problem` (no region graph) so the harness can be
tested without the geometry pipeline (config ``solver = "rearrange.bench.fakes:solve"``).
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.planners import get_planner
from rearrange.planners.base import (
    Capabilities,
    Move,
    Planner,
    PlannerResult,
    Status,
    register,
)
from rearrange.problem import Problem

_CAPS = Capabilities(monotone_only=True, complete=False, optimal=False, notes="test double")


@register
class EchoPlanner(Planner):
    """Moves every disc straight from start to goal; ``nodes`` depends on the seed."""

    name = "bench_echo"
    summary = "test double: solves at once"
    capabilities = _CAPS

    @dataclass
    class Options:
        extra: int = 0  # extra transfers to report (as if it used buffers)

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        moves = [Move(i, problem.start_pose(i), problem.goal_pose(i)) for i in range(problem.n)]
        nodes = int(rng.integers(1, 1000))
        return PlannerResult(
            Status.SOLVED,
            moves,
            {
                "nodes": nodes,
                "transfers": problem.n + self.options.extra,
                "buffers_used": self.options.extra,
            },
        )


@register
class SleepPlanner(Planner):
    """Ignores its deadline and sleeps forever (the harness must kill it)."""

    name = "bench_sleep"
    summary = "test double: hangs"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        while True:
            time.sleep(3600)


@register
class CrashPlanner(Planner):
    """Kills its own process: ``os._exit`` (mode "exit") or a segfault (mode "segv")."""

    name = "bench_crash"
    summary = "test double: crashes"
    capabilities = _CAPS

    @dataclass
    class Options:
        mode: str = "exit"

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        if self.options.mode == "segv":
            ctypes.string_at(0)  # reads address 0: SIGSEGV
        os._exit(3)


@register
class HogPlanner(Planner):
    """Allocates (and touches) 32 MiB blocks without bound; ``die`` aborts on failure."""

    name = "bench_hog"
    summary = "test double: eats memory"
    capabilities = _CAPS

    @dataclass
    class Options:
        die: bool = False

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        blocks = []
        try:
            while True:
                blocks.append(np.ones(4 * 2**20))  # 32 MiB, written (so resident)
                time.sleep(0.03)  # lets the supervisor sample the growth
        except MemoryError:
            if self.options.die:  # like a C extension that aborts when malloc fails
                os.abort()
            raise


@register
class RaisePlanner(Planner):
    """Raises an exception."""

    name = "bench_raise"
    summary = "test double: raises"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        raise RuntimeError("planner bug")


@register
class SlowPlanner(Planner):
    """Polls its deadline and returns ``timeout`` when it passes (a well-behaved slow one)."""

    name = "bench_slow"
    summary = "test double: times out politely"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        try:
            while True:
                deadline.check()
                time.sleep(0.005)
        except DeadlineExceeded:
            return PlannerResult(Status.TIMEOUT, None, {"nodes": 0})


@register
class SpawnPlanner(Planner):
    """Starts a subprocess that sleeps ten minutes, then hangs (both must die with the run)."""

    name = "bench_spawn"
    summary = "test double: leaves a subprocess"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        code = "import time; time.sleep(600)  # bench_spawn child"
        subprocess.Popen([sys.executable, "-c", code])
        while True:
            time.sleep(3600)


@register
class PrintPlanner(Planner):
    """Prints a numbered line as fast as it can until its deadline, then times out."""

    name = "bench_print"
    summary = "test double: floods its log"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        line = 0
        while not deadline.expired():
            for _ in range(1000):
                print(f"line {line} " + "x" * 60)
                line += 1
        print("the last line")
        return PlannerResult(Status.TIMEOUT, None, {"nodes": line})


@register
class PartialPlanner(Planner):
    """Claims ``solved`` after moving only disc 0 to its goal (a plan the checker rejects)."""

    name = "bench_partial"
    summary = "test double: a wrong plan"
    capabilities = _CAPS

    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        return PlannerResult(Status.SOLVED, [Move(0, problem.start_pose(0), problem.goal_pose(0))])


def solve(
    instance: Any,
    planner: str,
    params: dict | None = None,
    time_limit: float | None = 30.0,
    seed: int | None = 0,
    n_buffers: int | None = None,
) -> Any:
    """Run ``planner`` on ``instance`` without region graph or paths (harness tests only)."""
    t0 = time.perf_counter()
    cls = get_planner(planner)
    result = cls(**(params or {})).plan(
        Problem(instance), Deadline.after(time_limit), np.random.default_rng(seed)
    )
    stats = dict(result.stats)
    stats["time"] = time.perf_counter() - t0
    plan = SimpleNamespace(status=result.status.value, stats=stats, moves=result.moves)
    return SimpleNamespace(plan=plan, result=result, report=None)
