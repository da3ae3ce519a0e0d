"""The ``dense`` planner on discs of different sizes, and the default planner's hand-over to it.

Every plan goes through the pipeline (paths realized in each disc's own region graph, the
exact checker with ``r_i + r_j`` per pair) and must pass it.
"""

from __future__ import annotations

import pytest

from rearrange.check import check_plan
from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner
from rearrange.search.lower_bound import lower_bound


def _assert_checked(out) -> None:
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report is not None and out.report.valid and out.report.solved
    assert check_plan(out.plan).solved


def test_dense_says_it_handles_discs_of_different_sizes() -> None:
    assert get_planner("dense").capabilities.mixed_radii


@pytest.mark.parametrize(
    ("n", "density", "spread", "seed"),
    [
        (10, 0.2, (0.5, 1.5), 0),
        (12, 0.25, (0.5, 1.5), 1),
        (8, 0.3, (0.5, 1.5), 2),
        (10, 0.3, (0.8, 1.2), 3),
    ],
)
def test_random_mixed_instances_give_checked_plans(n, density, spread, seed) -> None:
    inst = generate_instance(n, density, seed=seed, radii_spread=spread)
    out = solve_outcome(inst, planner="dense", time_limit=None, seed=seed)
    _assert_checked(out)
    assert out.plan.stats["transfers"] >= out.plan.stats["lower_bound"]


def test_same_seed_same_plan() -> None:
    inst = generate_instance(10, 0.25, seed=4, radii_spread=(0.5, 1.5))
    a = solve_outcome(inst, planner="dense", time_limit=None, seed=5).plan
    b = solve_outcome(inst, planner="dense", time_limit=None, seed=5).plan
    assert a.status == "solved" and a.moves == b.moves


def test_informed_hands_over_to_dense_when_many_discs_must_park() -> None:
    """The greedy bound proves three or more discs must park: informed starts dense at once."""
    inst = next(
        inst
        for seed in range(40)
        if lower_bound(
            inst := generate_instance(10, 0.3, seed=seed, radii_spread=(0.5, 1.5)), time_limit=0
        ).feedback
        >= 3
    )
    out = solve_outcome(inst, planner="informed", time_limit=None, seed=0)
    _assert_checked(out)
    assert out.plan.stats["handed_over"] == "dense"
    assert out.plan.stats["lower_bound_feedback"] >= 3
