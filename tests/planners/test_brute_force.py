"""brute_force: the fewest buffer visits (0, 1, 2) over the candidate poses."""

from __future__ import annotations

import pytest
from nm_cases import chain, corridor_swap, ring, room_with_post, swap, two_swaps

from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.planners.base import PlannerOptionError


@pytest.mark.parametrize(
    ("make", "needed"),
    [(chain, 0), (swap, 1), (ring, 1), (room_with_post, 1), (two_swaps, 2)],
    ids=["chain", "swap", "ring", "room-with-post", "two-swaps"],
)
def test_classifies_the_hand_made_cases(make, needed):
    inst = make()
    out = solve_outcome(inst, planner="brute_force", time_limit=20, seed=0)
    assert out.plan.status == "solved"
    assert out.result.stats["buffers_needed"] == needed
    assert out.report.valid and out.report.solved
    assert out.report.buffers_used == needed and out.report.transfers == inst.n + needed


def test_corridor_swap_needs_more_than_two_buffers():
    out = solve_outcome(corridor_swap(), planner="brute_force", time_limit=20, seed=0)
    assert out.plan.status == "infeasible" and out.plan.moves == []
    assert out.result.stats["levels_exhausted"] == 3


def test_max_buffers_limits_the_levels():
    out = solve_outcome(
        two_swaps(), planner="brute_force", params={"max_buffers": 1}, time_limit=20
    )
    assert out.plan.status == "infeasible"
    with pytest.raises(PlannerOptionError, match=r"brute_force\.max_buffers must be <= 2"):
        solve_outcome(two_swaps(), planner="brute_force", params={"max_buffers": 3})


@pytest.mark.parametrize("seed", range(8))
def test_no_planner_beats_the_optimum(seed):
    inst = generate_instance(6, 0.3, seed=seed)
    best = solve_outcome(inst, planner="brute_force", time_limit=20, seed=seed)
    assert best.plan.status in ("solved", "infeasible")
    for planner in ("informed", "edfs_dp", "rrt_dfs_dp"):
        out = solve_outcome(inst, planner=planner, time_limit=1, seed=seed)
        if out.plan.status == "solved":
            assert out.report.valid
            if best.plan.status == "solved":
                assert out.report.buffers_used >= best.report.buffers_used
            else:  # more than two buffers needed
                assert out.report.buffers_used > 2
    if best.plan.status == "solved" and best.report.buffers_used <= 2:
        informed = solve_outcome(inst, planner="informed", time_limit=5, seed=seed)
        assert informed.plan.status == "solved"
        assert informed.report.buffers_used == best.report.buffers_used
