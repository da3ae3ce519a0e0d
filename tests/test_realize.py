"""Tests of realize_moves: symbolic moves become checked polylines, or a clear PathNotFound."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.check import check_moves
from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.examples import load as load_example
from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.pipeline import solve_outcome
from rearrange.problem import Move, Problem
from rearrange.realize import PathNotFound, realize_moves, walk_guide


def swap_and_shift() -> Problem:
    return Problem(load_example("swap-and-shift"))


def swap_moves(n: int) -> list[Move]:
    """Discs 0 and 1 swap through the instance's buffer (pose 2n), then disc 2 goes to its
    goal (which overlaps the buffer, so it has to wait until disc 0 has left it)."""
    buffer = 2 * n
    return [Move(0, 0, buffer), Move(1, 1, n + 1), Move(0, buffer, n + 0), Move(2, 2, n + 2)]


@pytest.mark.parametrize("use_graph", [True, False])
def test_swap_and_shift_plan_is_valid(use_graph):
    problem = swap_and_shift()
    moves = realize_moves(problem, swap_moves(problem.n), Deadline.never(), use_graph=use_graph)
    assert [m.object for m in moves] == [0, 1, 0, 2]
    report = check_moves(problem.instance, moves)
    assert report.valid and report.solved, report.summary()
    assert report.buffers_used == 1
    for m, move in zip(moves, swap_moves(problem.n), strict=True):
        assert m.path[0] == tuple(problem.poses[move.src])
        assert m.path[-1] == tuple(problem.poses[move.dst])


def test_blocked_move_names_move_and_object():
    problem = swap_and_shift()
    n = problem.n
    # disc 1 onto disc 0's start while disc 0 still stands there
    with pytest.raises(PathNotFound, match=r"move 1 \(object 1, pose 1 -> pose 4\)") as err:
        realize_moves(problem, [Move(2, 2, n + 2), Move(1, 1, n + 1)])
    assert err.value.move_index == 1 and err.value.obj == 1


def test_move_from_the_wrong_pose():
    problem = swap_and_shift()
    with pytest.raises(PathNotFound, match="stands on pose 0, not on pose 3"):
        realize_moves(problem, [Move(0, 3, 6)])


@pytest.mark.parametrize(
    ("move", "message"),
    [(Move(7, 0, 3), "no object 7"), (Move(0, 0, 99), "destination pose 99 does not exist")],
)
def test_bad_indices(move, message):
    with pytest.raises(PathNotFound, match=message):
        realize_moves(swap_and_shift(), [move])


def test_deadline_is_polled():
    problem = swap_and_shift()
    expired = Deadline.after(0.0)
    with pytest.raises(DeadlineExceeded):
        realize_moves(problem, swap_moves(problem.n), expired)


def test_empty_plan():
    assert realize_moves(swap_and_shift(), []) == []


def test_walk_guide_follows_the_walk():
    inst = generate_instance(20, 0.2, seed=4)
    problem = Problem(inst)
    graph = problem.graph()
    n = inst.n
    walks = []
    for obj in range(n):  # everyone else on its start
        walk = graph.find_walk(obj, n + obj, ((1 << n) - 1) & ~(1 << obj))
        if walk and len(walk) > 3:
            walks.append(walk)
    assert walks
    for walk in walks:
        guide = walk_guide(graph, walk, problem.poses)
        assert guide is not None and guide.ndim == 2 and guide.shape[1] == 2
        # every covered face of the walk lies within 2r of the guide's points
        for f in walk:
            if graph.labels[f]:
                x, y = graph.face_point(f)
                d = np.hypot(guide[:, 0] - x, guide[:, 1] - y).min()
                assert d <= 2 * inst.radius * (1 + 1e-3)


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.1, 0), (20, 0.2, 1), (30, 0.2, 2)])
def test_solved_plans_are_checked_valid(n, density, seed):
    inst = generate_instance(n, density, seed=seed)
    out = solve_outcome(inst, planner="informed", time_limit=30)
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report is not None and out.report.valid and out.report.solved
    assert out.plan.stats["path_seconds"] >= 0
    # the polylines really are ours: not every move is a straight segment
    assert any(len(m.path) > 2 for m in out.plan.moves) or n <= 10


def test_monotone_room_with_touching_discs():
    # three discs in a row along the floor, exactly touching, each shifts right by one slot
    r = 1.0
    inst = Instance.model_validate(
        {
            "workspace": {"width": 12, "height": 4},
            "radius": r,
            "starts": [[1, 1], [3, 1], [5, 1]],
            "goals": [[7, 1], [9, 1], [11, 1]],
        }
    )
    problem = Problem(inst)
    moves = [Move(2, 2, 5), Move(1, 1, 4), Move(0, 0, 3)]
    plan = realize_moves(problem, moves, use_graph=False)
    report = check_moves(inst, plan)
    assert report.valid and report.solved, report.summary()
