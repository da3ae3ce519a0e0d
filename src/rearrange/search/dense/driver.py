"""The dense search's driver: forward and backward attempts, shortening, the best plan.

Each attempt (:class:`~rearrange.search.dense.attempt.Attempt`) runs an arrival order
(:func:`~rearrange.search.dense.order.arrival_order`) on the instance (*forward*) or on the
instance with starts and goals exchanged (*backward*: its steps, reversed, are a plan of the
original, because every move is reversible).  Attempts alternate direction; the first two
follow the CP-SAT order without noise, later ones add seeded noise to the spot scores.  Each
plan is checked on the region graph of the final problem (starts, goals, spots used),
shortened (:func:`~rearrange.search.shorten.shorten_moves` merges a disc's consecutive moves,
so a parked disc's two moves become one where the plan allows) and the fewest transfers are
kept.  Without ``optimize`` the search stops after ``attempts`` attempts once it has a plan
(or at once when the plan meets the lower bound); with it, it goes on until the deadline.
It never claims ``infeasible``: without a plan it keeps trying until the deadline.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.geometry.region_graph import RegionGraph
from rearrange.search.dense.attempt import Attempt
from rearrange.search.dense.order import Dependencies, arrival_order, walk_dependencies
from rearrange.search.lower_bound import lower_bound
from rearrange.search.parking import (
    ParkedPlan,
    reverse_steps,
    steps_problem,
    steps_to_moves,
)
from rearrange.search.shorten import replay_ok, shorten_moves

if TYPE_CHECKING:
    from rearrange.instance import Instance
    from rearrange.problem import Move, Problem

__all__ = ["DenseOptions", "dense_plan"]


@dataclass(frozen=True)
class DenseOptions:
    """Parameters of the dense search (and of the ``dense`` planner).

    Attributes
    ----------
    attempts
        Attempts after the first plan before returning the best (without ``optimize``).
    optimize
        Keep making attempts until the deadline, returning the best plan.
    backward
        Alternate forward attempts with backward ones (planned from the goals).
    order_seconds
        CP-SAT's time for the arrival order of each direction.
    spots
        Spot candidates per turn (0: ``max(24, n)``).
    steps_per_n
        An attempt gives up after this many moves per disc.
    noise
        Random noise added to the spot scores of the attempts after the first two.
    shorten
        Merge detours of every plan (:mod:`rearrange.search.shorten`).
    reserve
        Seconds per disc kept for path realization and the checker (with a time limit).
    """

    attempts: int = 2
    optimize: bool = False
    backward: bool = True
    order_seconds: float = 1.0
    spots: int = 0
    steps_per_n: int = 6
    noise: float = 0.5
    shorten: bool = True
    reserve: float = 0.12

    def __post_init__(self) -> None:
        for name in ("attempts", "spots", "steps_per_n"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"dense.{name} must be an integer >= 0, got {value!r}")
        for name in ("order_seconds", "noise", "reserve"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
                raise ValueError(f"dense.{name} must be a number >= 0, got {value!r}")
        for name in ("optimize", "backward", "shorten"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"dense.{name} must be true or false")
        if self.steps_per_n < 1:
            raise ValueError("dense.steps_per_n must be >= 1")


def swapped(instance: Instance) -> Instance:
    """The instance with starts and goals exchanged (for backward attempts)."""
    data = instance.model_dump()
    data["starts"], data["goals"] = data["goals"], data["starts"]
    return type(instance).model_validate(data)


@dataclass
class _Direction:
    instance: Instance
    graph: RegionGraph
    deps: Dependencies
    order: list[int]
    parked: set[int]


@dataclass
class _Best:
    moves: list[Move] | None = None
    problem: Problem | None = None
    spots: int = 0
    found_at: float = math.nan
    first_at: float = math.nan
    first_transfers: int = 0
    history: list[tuple[float, int]] = field(default_factory=list)


def _direction(instance: Instance, deadline: Deadline, seconds: float) -> _Direction:
    n = instance.n
    graph = RegionGraph.build(
        instance.free_space, instance.poses()[: 2 * n], instance.radius, deadline=deadline
    )
    starts = np.asarray(instance.starts, float).reshape(-1, 2)
    goals = np.asarray(instance.goals, float).reshape(-1, 2)
    unfinished = [i for i in range(n) if not np.array_equal(starts[i], goals[i])]
    deps = walk_dependencies(graph, n, unfinished, deadline)
    x0, y0, x1, y1 = instance.free_space.bounds
    wall = deadline.remaining() / 4 if math.isfinite(deadline.at) else None
    order, parked = arrival_order(deps, goals, (x0, y0, x1, y1), seconds, wall_limit=wall)
    return _Direction(instance, graph, deps, order, parked)


def dense_plan(
    instance: Instance,
    deadline: Deadline,
    rng: np.random.Generator,
    options: DenseOptions | None = None,
) -> ParkedPlan:
    """Run the dense search (module docstring) until done or ``deadline`` (minus a reserve).

    Returns the best plan found (``moves None``: none before the deadline; never a claim
    that none exists).
    """
    opts = options or DenseOptions()
    t0 = time.perf_counter()
    n = instance.n
    inner = deadline
    if math.isfinite(deadline.at):
        reserve = min(0.3 * deadline.remaining(), 1.0 + opts.reserve * n)
        inner = Deadline(deadline.at - reserve, deadline.started)
    stats: dict[str, Any] = {"attempts": 0, "forward_plans": 0, "backward_plans": 0, "graphs": 0}
    best = _Best()
    cap = 1.0 if not math.isfinite(inner.at) else min(1.0, 0.05 * max(inner.remaining(), 0.0))
    bound = lower_bound(instance, time_limit=cap)
    stats["lower_bound"] = bound.value
    directions: list[_Direction] = []
    try:
        directions.append(_direction(instance, inner, opts.order_seconds))
        stats["order_parked"] = len(directions[0].parked)
        since_plan = 0
        k = 0
        while True:
            inner.check()
            if best.moves is not None and not opts.optimize and since_plan >= opts.attempts:
                break
            if best.moves is not None and len(best.moves) <= bound.value:
                break
            if opts.backward and len(directions) == 1 and k == 1:  # made when first needed
                directions.append(_direction(swapped(instance), inner, opts.order_seconds))
            d = directions[k % len(directions)]
            backward = d.instance is not instance
            noise = 0.0 if k < (2 if opts.backward else 1) else opts.noise
            attempt = Attempt(
                d.instance,
                d.deps,
                d.graph,
                rng,
                inner,
                opts.spots or max(24, n),
                opts.steps_per_n,
                noise,
            )
            k += 1
            stats["attempts"] += 1
            if best.moves is not None:
                since_plan += 1
            order = d.order
            if noise:  # later attempts: the order locally shuffled too
                jitter = rng.normal(0.0, 1.5 * noise, len(order))
                order = [
                    x for _, x in sorted(zip(np.arange(len(order)) + jitter, order, strict=True))
                ]
            res = attempt.run(order)
            stats["graphs"] += attempt.graphs
            if res is None:
                continue
            steps = reverse_steps(res.steps) if backward else res.steps
            problem = steps_problem(instance, res.spots)
            moves = steps_to_moves(instance, steps)
            graph = problem.graph(inner)
            start = problem.initial_arrangement()
            if not replay_ok(graph, list(start), moves, inner):
                stats["rejected"] = stats.get("rejected", 0) + 1
                continue
            stats["backward_plans" if backward else "forward_plans"] += 1
            if opts.shorten:
                moves = shorten_moves(graph, start, moves, inner)
            if best.moves is None or len(moves) < len(best.moves):
                now = time.perf_counter() - t0
                if best.moves is None:
                    best.first_at, best.first_transfers = now, len(moves)
                best.moves, best.problem, best.found_at = moves, problem, now
                best.spots = len(res.spots)
                best.history.append((round(now, 3), len(moves)))
    except DeadlineExceeded:
        pass
    stats["seconds"] = time.perf_counter() - t0
    if best.moves is None:
        return ParkedPlan(None, None, stats, "no plan before the time limit (not a proof)")
    stats.update(
        transfers_found=len(best.moves),
        spots_used=best.spots,
        first_plan_seconds=best.first_at,
        first_plan_transfers=best.first_transfers,
        best_plan_seconds=best.found_at,
        improvements=best.history,
    )
    return ParkedPlan(best.moves, best.problem, stats)
