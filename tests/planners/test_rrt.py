"""The RRT-style baselines: checked plans, no false claims, limits, determinism."""

from __future__ import annotations

import time

import numpy as np
import pytest
from nm_cases import chain, corridor_swap, ring, room_with_post, swap, two_swaps

from rearrange.deadline import Deadline
from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.problem import Move, Problem
from rearrange.search.routed import RoutedSearch
from rearrange.search.tree import (
    ArrangementTree,
    fmrs_local,
    mrs_local,
    random_perturbation,
)

RRTS = ["rrt_mrs", "rrt_fmrs", "rrt_dfs_dp", "supernode_rrt"]


@pytest.mark.parametrize("planner", RRTS)
@pytest.mark.parametrize(
    "make", [swap, ring, two_swaps, chain, room_with_post], ids=lambda f: f.__name__
)
def test_hand_made_cases_give_checked_plans(planner, make):
    inst = make()
    out = solve_outcome(inst, planner=planner, time_limit=5, seed=0)
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report.valid and out.report.solved
    assert out.report.transfers == inst.n + out.report.buffers_used


@pytest.mark.parametrize("planner", RRTS)
def test_corridor_swap_times_out_within_the_limit(planner):
    # best of three: under `pytest -n 2` a neighbour starting Ray or a process pool can stall
    # this process for a moment (seen once in CI); a planner that overruns always fails
    elapsed = []
    for _ in range(3):
        t0 = time.perf_counter()
        out = solve_outcome(corridor_swap(), planner=planner, time_limit=0.4, seed=0)
        elapsed.append(time.perf_counter() - t0)
        assert out.plan.status == "timeout" and out.plan.moves == []
        if elapsed[-1] < 0.4 + 0.2:
            break
    assert min(elapsed) < 0.4 + 0.2, elapsed


@pytest.mark.parametrize("planner", RRTS)
def test_random_instances_and_same_seed_same_plan(planner):
    for seed in range(3):
        inst = generate_instance(8, 0.25, seed=seed)
        a = solve_outcome(inst, planner=planner, time_limit=3, seed=seed)
        assert a.plan.status in ("solved", "timeout")
        if a.plan.status == "solved":
            assert a.report.valid and a.report.solved
            b = solve_outcome(inst, planner=planner, time_limit=3, seed=seed)
            assert [m.model_dump() for m in a.plan.moves] == [m.model_dump() for m in b.plan.moves]


def _search(inst) -> RoutedSearch:
    problem = Problem(inst, np.array([[5.0, 8.5]]))
    return RoutedSearch(problem, problem.graph())


def test_local_planners_start_from_any_arrangement():
    inst = swap()
    search = _search(inst)
    parked = (4, 1)  # disc 0 on the buffer: now disc 1, then disc 0 go straight home
    for make_local in (mrs_local, fmrs_local):
        moves, _ = make_local(search)(parked, Deadline.never())
        assert moves is not None
        assert [(m.obj, m.src, m.dst) for m in moves] == [(1, 1, 3), (0, 4, 2)]
        moves, _ = make_local(search)(search.start, Deadline.never())
        assert moves is None  # the swap itself is not monotone


def test_random_perturbation_moves_a_disc_to_a_free_reachable_pose():
    search = _search(swap())
    rng = np.random.default_rng(0)
    for _ in range(10):
        move = random_perturbation(search, search.start, rng)
        assert move is not None and move.dst not in (0, 1, 2 + move.obj)
        occupied = 1 << search.start[1 - move.obj]
        assert search.graph.query(move.src, move.dst, occupied).ok


def test_arrangement_tree_records_paths():
    tree = ArrangementTree((0, 1))
    a = tree.add((0, 1), [Move(0, 0, 4)])
    b = tree.add(a, [Move(1, 1, 3), Move(0, 4, 2)])
    assert tree.add((0, 1), [Move(0, 0, 4)]) is None and len(tree) == 3
    assert b == (2, 3)
    assert [(m.obj, m.dst) for m in tree.moves_to(b)] == [(0, 4), (1, 3), (0, 2)]
