"""Polishing plans: runs of a disc's moves collapsed at any time within them, or re-parked."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from rearrange.deadline import Deadline
from rearrange.generation import generate_instance
from rearrange.problem import Move, Problem
from rearrange.search.dense import DenseOptions, dense_plan
from rearrange.search.dense.polish import polish_moves
from rearrange.search.shorten import replay_ok

sys.path.insert(0, str(Path(__file__).parent.parent.parent / "planners"))  # nm_cases
from nm_cases import swap


def _swap_graph():
    # poses: starts 0 (3, 5), 1 (7, 5); goals 2 = start 1, 3 = start 0; buffers 4, 5, 6
    return Problem(swap(), np.array([[5.0, 8.0], [5.0, 2.0], [2.0, 8.5]])).graph()


def test_a_park_disappears_when_the_disc_moves_later_instead():
    graph = _swap_graph()
    # disc 1 parks at 5 at once, though it could simply wait until disc 0 has left
    moves = [Move(1, 1, 5), Move(0, 0, 4), Move(1, 5, 3), Move(0, 4, 2)]
    assert replay_ok(graph, [0, 1], moves, Deadline.never())
    polished = polish_moves(graph, [0, 1], moves, Deadline.never())
    assert polished == [Move(0, 0, 4), Move(1, 1, 3), Move(0, 4, 2)]


def test_a_spot_to_spot_run_becomes_one_park():
    graph = _swap_graph()
    # disc 0 hops 4 -> 6 -> 5 while parked; one park on any of them would do
    moves = [Move(0, 0, 4), Move(0, 4, 6), Move(1, 1, 3), Move(0, 6, 5), Move(0, 5, 2)]
    polished = polish_moves(graph, [0, 1], moves, Deadline.never())
    assert len(polished) == 3
    assert replay_ok(graph, [0, 1], polished, Deadline.never())


def test_a_needed_park_stays():
    graph = _swap_graph()
    moves = [Move(0, 0, 4), Move(1, 1, 3), Move(0, 4, 2)]
    assert polish_moves(graph, [0, 1], moves, Deadline.never()) == moves


def test_a_plan_that_does_not_replay_comes_back_unchanged():
    graph = _swap_graph()
    moves = [Move(0, 0, 2), Move(1, 1, 3)]  # disc 0 onto disc 1's start while it stands there
    assert polish_moves(graph, [0, 1], moves, Deadline.never()) == moves


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.35, 1), (12, 0.3, 2), (10, 0.4, 5)])
def test_dense_plans_never_grow_and_still_replay(n, density, seed):
    inst = generate_instance(n, density, seed=seed)
    opts = DenseOptions(attempts=0, polish=False)
    found = dense_plan(inst, Deadline.after(60), np.random.default_rng(0), opts)
    assert found.moves is not None
    graph = found.problem.graph()
    start = found.problem.initial_arrangement()
    polished = polish_moves(graph, start, found.moves, Deadline.never())
    assert len(polished) <= len(found.moves)
    at = list(start)
    assert replay_ok(graph, at, polished, Deadline.never())
    assert at == [found.problem.goal_pose(i) for i in range(n)]
    assert polish_moves(graph, start, found.moves, Deadline.never()) == polished  # deterministic


def test_a_passed_deadline_gives_the_plan_back_as_it_came():
    graph = _swap_graph()
    moves = [Move(1, 1, 5), Move(0, 0, 4), Move(1, 5, 3), Move(0, 4, 2)]
    assert polish_moves(graph, [0, 1], moves, Deadline.after(0.0)) == moves


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.35, 1), (10, 0.4, 5)])
def test_answers_read_off_the_query_without_the_disc_equal_the_full_query(n, density, seed):
    # _ok answers most questions from the move's query without the waiting disc (its
    # blockers, its walk); every answer must be the region graph's own
    from rearrange.search.dense.polish import _Polisher

    inst = generate_instance(n, density, seed=seed)
    opts = DenseOptions(attempts=0, polish=False)
    found = dense_plan(inst, Deadline.after(60), np.random.default_rng(0), opts)
    graph = found.problem.graph()
    start = found.problem.initial_arrangement()
    plan = list(found.moves)
    polisher = _Polisher(
        graph, list(start), plan, list(range(len(graph.pose_face))), Deadline.never()
    )
    asked = 0
    for u, m in enumerate(plan):
        for obj in {0, n // 2, n - 1} - {m.obj}:
            for pose in range(len(graph.pose_face)):
                mask = 0
                for j, p in enumerate(polisher.ats[u]):
                    if j != m.obj:
                        mask |= 1 << (pose if j == obj else p)
                full = not (mask >> m.src) & 1 and graph.query(m.src, m.dst, mask).ok
                assert polisher._ok(u, obj, pose) == full, (u, obj, pose)
                asked += 1
    assert asked > 1000


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.35, 1), (12, 0.3, 2)])
def test_answers_read_off_earlier_queries_equal_the_graphs_own(n, density, seed):
    # _query answers from the blockers of earlier failures and the walks of earlier
    # successes between the same poses; on random masks every answer is the graph's own
    from rearrange.search.dense.polish import _Polisher

    inst = generate_instance(n, density, seed=seed)
    opts = DenseOptions(attempts=0, polish=False)
    found = dense_plan(inst, Deadline.after(60), np.random.default_rng(0), opts)
    graph = found.problem.graph()
    start = found.problem.initial_arrangement()
    n_poses = len(graph.pose_face)
    polisher = _Polisher(graph, list(start), list(found.moves), [], Deadline.never())
    rng = np.random.default_rng(seed)
    pairs = [tuple(int(x) for x in rng.choice(n_poses, 2, replace=False)) for _ in range(12)]
    read_off = 0
    for _ in range(150):
        for src, dst in pairs:
            others = [p for p in range(n_poses) if p not in (src, dst)]
            taken = rng.choice(others, int(rng.integers(0, n)), replace=False)
            mask = sum(1 << int(p) for p in taken)
            read_off += polisher._known(src, dst, mask) is not None
            assert polisher._query(src, dst, mask, 0) == graph.query(src, dst, mask).ok
    assert read_off > 100  # the memory answered a good share without a search
