"""The solve pipeline: instance -> region graph -> planner -> polylines -> exact check -> plan.

:func:`solve` runs every step under ONE :class:`~rearrange.deadline.Deadline`, so a time limit
covers the graph build, the planning and the path realization alike, and turns whatever
happens into a :class:`~rearrange.plan.Plan` with a status:

* ``solved``: the planner's moves, realized as polylines, passed the exact checker;
* ``infeasible``: the planner exhausted its search space (for a complete planner: a proof);
* ``timeout``: the deadline passed (a planner's best plan so far is kept when it checks);
* ``error``: the planner raised, the moves could not be realized, the checker rejected
  them, or the planner's memory cap (``max_memory_mib``, every planner's parameter) was
  reached before any plan (the message says which; a plan never claims ``solved`` without
  the checker's word).  A planner stopped by its memory cap with a plan in hand ends as
  ``timeout`` with that plan.

Examples
--------
>>> from rearrange import examples
>>> plan = solve(examples.load("swap-and-shift"), planner="dfs_dp")  # doctest: +SKIP
>>> plan.status                                                       # doctest: +SKIP
'infeasible'

:func:`solve_outcome` is the same run returning the planner's raw result and the checker's
report beside the plan (the bench harness and the CLI use it).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from rearrange.check import CheckReport, check_plan
from rearrange.deadline import Deadline, DeadlineExceeded, MemoryCapExceeded, memory_cap
from rearrange.generation import sample_buffers
from rearrange.geometry.normalize import Normalization
from rearrange.geometry.passages import tight_passage
from rearrange.instance import Instance
from rearrange.plan import Plan, PlanMove
from rearrange.planners import get_planner
from rearrange.planners.base import PlannerResult, Status, require_supported
from rearrange.problem import Problem
from rearrange.realize import realize_moves
from rearrange.search.buffers import default_buffer_count
from rearrange.search.corridor import corridor_plan
from rearrange.search.lower_bound import lower_bound

__all__ = ["DEFAULT_PLANNER", "SolveOutcome", "solve", "solve_outcome"]

#: The planner ``rearrange solve`` uses when none is named: the strongest one available.
DEFAULT_PLANNER = "informed"


@dataclass
class SolveOutcome:
    """A plan (always), the planner's raw result, and the checker's report (solved plans)."""

    plan: Plan
    result: PlannerResult
    report: CheckReport | None


def _sampled_buffers(
    instance: Instance, count: int | None, rng: np.random.Generator
) -> np.ndarray | None:
    if count is None:
        count = default_buffer_count(instance.n)
    if count <= 0 or instance.free_space.area <= 0:  # no room to sample in (a corridor 2r deep)
        return None
    return sample_buffers(instance, int(count), rng)


def _capped(result: PlannerResult, message: str) -> PlannerResult:
    """A run the memory cap ended: ``timeout`` with the best plan so far, else ``error``."""
    if result.status == Status.SOLVED:
        return result  # finished before the cap bit
    if result.moves and result.status == Status.TIMEOUT:
        return PlannerResult(Status.TIMEOUT, result.moves, result.stats, message, result.problem)
    return PlannerResult(Status.ERROR, stats=result.stats, message=message)


#: Seconds the lower bound may take at most (exact in milliseconds on generated instances up to
#: n = 100; past its cap it is still a proven bound, marked inexact).
BOUND_SECONDS = 2.0
#: With less time than this left, only the greedy bounds run: loading OR-Tools alone can take
#: seconds, and the bound must not make a run overrun its time limit.
BOUND_SOLVER_MIN_SECONDS = 2.0


def _bound_stats(instance: Instance, transfers: int | None, deadline: Deadline) -> dict[str, Any]:
    """``lower_bound`` (and ``transfers_per_bound`` for a solved plan) for the plan's stats.

    A proven lower bound on the transfers of any plan
    (:func:`rearrange.search.lower_bound.lower_bound`), so every plan says how far from optimal
    it is at most.  It runs in what is left of the run's deadline: the exact solver only with
    :data:`BOUND_SOLVER_MIN_SECONDS` left, else the greedy bounds (still proven, maybe inexact).
    """
    left = deadline.remaining()
    cap = min(BOUND_SECONDS, left) if left >= BOUND_SOLVER_MIN_SECONDS else 0.0
    bound = lower_bound(instance, time_limit=cap)
    out: dict[str, Any] = {
        "lower_bound": bound.value,
        "lower_bound_exact": bound.exact,
        "lower_bound_seconds": bound.seconds,
    }
    if transfers is not None and bound.value > 0:
        out["transfers_per_bound"] = transfers / bound.value
    return out


def solve(
    instance: Instance,
    planner: str | None = None,
    *,
    time_limit: float | None = 30.0,
    seed: int | None = 0,
    params: dict[str, Any] | None = None,
    n_buffers: int | None = None,
) -> Plan:
    """Plan ``instance`` and return the checked :class:`~rearrange.plan.Plan` (any status).

    ``planner=None`` is :data:`DEFAULT_PLANNER`.  See :func:`solve_outcome` for the arguments.
    """
    return solve_outcome(
        instance,
        planner or DEFAULT_PLANNER,
        params=params,
        time_limit=time_limit,
        seed=seed,
        n_buffers=n_buffers,
    ).plan


def solve_outcome(
    instance: Instance,
    planner: str = DEFAULT_PLANNER,
    params: dict[str, Any] | None = None,
    time_limit: float | None = 30.0,
    seed: int | None = 0,
    n_buffers: int | None = None,
) -> SolveOutcome:
    """Solve ``instance`` with ``planner`` within ``time_limit`` seconds (``None``: no limit).

    Non-monotone planners get ``n_buffers`` sampled candidate buffers (default: the
    non-monotone helper's count for the instance's size) besides the instance's own.  The
    planner gets a private ``numpy.random.Generator`` seeded with ``seed``.

    Raises
    ------
    KeyError
        Unknown planner name (the message lists the known ones).
    rearrange.planners.base.PlannerOptionError
        A parameter the planner does not have, or of the wrong type.
    rearrange.instance.MixedRadiiError
        Discs of different sizes for a planner that handles one radius only.
    rearrange.instance.InstanceError
        Coordinates that doubles cannot hold to the geometry's tolerances (the message says
        which; see :mod:`rearrange.geometry.normalize`).

    Everything between the instance and the checker runs in the normalised frame (corner at
    the origin, radius 1); the polylines are mapped back before the exact check.
    """
    t_start = time.perf_counter()
    deadline = Deadline.after(time_limit)
    cls = get_planner(planner)
    require_supported(instance, cls.capabilities, planner)
    params = dict(params or {})
    algo = cls(**params)
    norm = Normalization.of(instance)
    work = norm.instance
    rng = np.random.default_rng(seed)
    stats: dict[str, Any] = {"seed": seed, "params": {**cls.parameters(), **params}}
    if time_limit is not None:
        stats["time_limit"] = time_limit

    graph_seconds = planning_seconds = path_seconds = 0.0
    plan_moves: list[PlanMove] = []
    report: CheckReport | None = None
    result: PlannerResult
    lane = corridor_plan(instance, deadline)
    if lane is not None:  # no disc can pass another: decided exactly, for every planner
        stats["corridor"] = lane.axis
        result = PlannerResult(Status(lane.status), message=lane.message)
        plan_moves = lane.moves
    else:
        try:
            caps = cls.capabilities
            sample = not caps.monotone_only and caps.candidate_buffers
            extra = _sampled_buffers(work, n_buffers, rng) if sample else None
            problem = Problem(work, extra)
            stats["n_buffers"] = problem.n_poses - 2 * problem.n
            # the planner's memory cap covers the graph and the planning (every deadline polled)
            with memory_cap(algo.common.max_memory_mib) as guard:
                t0 = time.perf_counter()
                try:
                    graph = problem.graph(deadline)
                finally:
                    graph_seconds = time.perf_counter() - t0
                stats["faces"] = graph.n_faces
                stats["poses"] = graph.n_poses
                t0 = time.perf_counter()
                try:
                    result = algo.plan(problem, deadline, rng)
                except DeadlineExceeded as err:
                    result = PlannerResult(Status.TIMEOUT, message=str(err) or "time limit reached")
                except Exception as err:  # a planner bug must not take the caller down
                    result = PlannerResult(Status.ERROR, message=f"{type(err).__name__}: {err}")
                finally:
                    planning_seconds = time.perf_counter() - t0
            if guard is not None and guard.reached:
                result = _capped(result, guard.message())
            if result.moves and result.status in (Status.SOLVED, Status.TIMEOUT):
                t0 = time.perf_counter()
                try:
                    realized = result.problem or problem
                    plan_moves = realize_moves(realized, result.moves, deadline)
                    plan_moves = norm.moves_back(plan_moves, realized.poses)
                except DeadlineExceeded:
                    plan_moves = []
                    result = PlannerResult(
                        Status.TIMEOUT, stats=result.stats, message="time limit reached in paths"
                    )
                except Exception as err:
                    plan_moves = []
                    result = PlannerResult(
                        Status.ERROR,
                        stats=result.stats,
                        message=f"path realization failed: {type(err).__name__}: {err}",
                    )
                finally:
                    path_seconds = time.perf_counter() - t0
        except MemoryCapExceeded as err:
            result = PlannerResult(Status.ERROR, message=f"{err} building the graph")
        except DeadlineExceeded:
            result = PlannerResult(Status.TIMEOUT, message="time limit reached building the graph")
        except Exception as err:
            result = PlannerResult(Status.ERROR, message=f"{type(err).__name__}: {err}")

    if result.status == Status.INFEASIBLE and lane is None:
        tight = tight_passage(instance)
        if tight is not None:  # the region graph missed a passage: that infeasible is no proof
            result = PlannerResult(
                Status.ERROR,
                stats=result.stats,
                message=f"the workspace has a passage exactly as wide as a disc of radius "
                f"{tight:g}, which the region graph cannot represent: its 'infeasible' "
                "would be no proof",
            )
    status = result.status
    if status == Status.SOLVED and not result.moves and lane is None:
        plan_moves = []  # every disc already stands on its goal
    t0 = time.perf_counter()
    if status in (Status.SOLVED, Status.TIMEOUT) and (plan_moves or status == Status.SOLVED):
        candidate = Plan(instance=instance, planner=planner, status=status.value, moves=plan_moves)
        report = check_plan(candidate)
        if not (report.solved if status == Status.SOLVED else report.valid):
            msg = f"checker rejected the plan: {report.summary()}"
            result = PlannerResult(Status.ERROR, stats=result.stats, message=msg)
            status, plan_moves = Status.ERROR, []
    check_seconds = time.perf_counter() - t0

    stats.update(
        {k: v for k, v in result.stats.items() if k not in stats},
    )
    stats.update(
        time=time.perf_counter() - t_start,
        graph_seconds=graph_seconds,
        planning_seconds=planning_seconds,
        path_seconds=path_seconds,
        check_seconds=check_seconds,
        nodes=int(result.stats.get("nodes", 0)),
        transfers=len(plan_moves),
        buffers_used=report.buffers_used if report is not None and plan_moves else 0,
    )
    solved_transfers = len(plan_moves) if status == Status.SOLVED else None
    stats.update(_bound_stats(instance, solved_transfers, deadline))
    if result.message:
        stats["message"] = result.message
    plan = Plan(
        instance=instance, planner=planner, status=status.value, moves=plan_moves, stats=stats
    )
    return SolveOutcome(plan=plan, result=result, report=report)
