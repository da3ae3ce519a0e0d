"""One attempt of the dense search: a turn's graph kept while its spots stay the same."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.deadline import Deadline
from rearrange.generation import generate_instance
from rearrange.search.dense.attempt import Attempt
from rearrange.search.dense.driver import _direction
from rearrange.search.lower_bound import lower_bound
from rearrange.search.parking import steps_problem, steps_to_moves
from rearrange.search.shorten import replay_ok


def _attempt(inst, reuse: bool) -> tuple[Attempt, object]:
    d = _direction(inst, Deadline.never(), set(lower_bound(inst).feedback_set))
    attempt = Attempt(
        inst, d.deps, d.graph, np.random.default_rng(0), Deadline.never(), 24, reuse=reuse
    )
    return attempt, attempt.run(d.feedback_order)


@pytest.mark.parametrize(("n", "density", "seed"), [(14, 0.3, 0), (16, 0.3, 3)])
def test_kept_graphs_save_builds_and_the_plan_replays_exactly(n, density, seed):
    inst = generate_instance(n, density, seed=seed)
    attempt, res = _attempt(inst, reuse=True)
    assert res is not None
    assert attempt.reused > 0  # some turns kept the last turn's graph
    fresh, _ = _attempt(inst, reuse=False)
    assert fresh.reused == 0 and attempt.graphs < fresh.graphs
    # the steps, asked on the graph of the final problem (starts, goals, spots used)
    problem = steps_problem(inst, res.spots)
    moves = steps_to_moves(inst, res.steps)
    start = list(problem.initial_arrangement())
    assert replay_ok(problem.graph(), start, moves, Deadline.never())
    assert start == [problem.goal_pose(i) for i in range(n)]  # every disc home
