"""Discs of different sizes, by hand: gaps only small discs pass, orders that only work big
first, buffers only some discs fit in (see ``mixed_cases``).  Every solved plan passes the
exact checker (the pipeline runs it; checked again here)."""

from __future__ import annotations

import pytest
from mixed_cases import NARROW, WIDE, big_first, gap, two_alcoves

from rearrange.check import check_plan
from rearrange.instance import parse_instance
from rearrange.pipeline import solve
from rearrange.plan import Plan
from rearrange.problem import Move, Problem
from rearrange.realize import PathNotFound, realize_moves


def solved(inst, planner: str) -> Plan:
    plan = solve(inst, planner=planner, time_limit=30, seed=0, n_buffers=0)
    assert plan.status == "solved", plan.stats.get("message")
    assert check_plan(plan).solved
    return plan


def order(plan: Plan) -> list[int]:
    return [m.object for m in plan.moves]


@pytest.mark.parametrize("planner", ["dfs_dp", "mrs", "informed", "fmrs", "ip"])
def test_a_small_disc_passes_the_gap_monotone(planner: str) -> None:
    plan = solved(gap(0.6), planner)
    assert len(plan.moves) == 2


@pytest.mark.parametrize("planner", ["dfs_dp", "mrs"])
def test_a_big_disc_cannot_pass_the_gap_monotone(planner: str) -> None:
    plan = solve(gap(1.4), planner=planner, time_limit=30)
    assert plan.status == "infeasible"


@pytest.mark.parametrize("planner", ["informed", "brute_force", "edfs_dp"])
def test_a_big_disc_passes_once_the_other_parks_in_the_alcove(planner: str) -> None:
    plan = solved(gap(1.4), planner)
    assert order(plan) == [1, 0, 1]
    assert plan.moves[0].path[-1] == (10.0, 5.5)


@pytest.mark.parametrize("planner", ["dfs_dp", "mrs", "informed", "fmrs", "ip"])
def test_the_only_order_is_big_first(planner: str) -> None:
    assert order(solved(big_first(), planner)) == [1, 0]


def test_small_first_is_no_plan() -> None:
    problem = Problem(big_first())
    with pytest.raises(PathNotFound, match=r"move 1 \(object 1"):
        realize_moves(problem, [Move(0, 0, 2), Move(1, 1, 3)])


@pytest.mark.parametrize("planner", ["informed", "brute_force"])
def test_the_big_disc_parks_in_the_wide_alcove_only(planner: str) -> None:
    plan = solved(two_alcoves(), planner)
    assert order(plan) == [1, 0, 1]
    assert plan.moves[0].path[-1] == (16.0, 5.5)


@pytest.mark.parametrize("planner", ["informed", "brute_force"])
def test_without_the_wide_alcove_the_big_disc_parks_on_the_small_ones_start(planner) -> None:
    # the small disc waits in the narrow alcove, the big one on the small one's start (a
    # copy of that pose, counted with the big radius), then both go home
    plan = solved(two_alcoves(wide=False), planner)
    assert order(plan) == [0, 1, 0, 1]
    assert plan.moves[0].path[-1] == (6.2, 5.5) and plan.moves[1].path[-1] == (2.0, 2.0)


def test_small_discs_poses_are_copied_as_buffers_for_bigger_discs() -> None:
    problem = Problem(two_alcoves(wide=False))
    assert problem.copy_of == {5: 0, 6: 2}  # the small disc's start and goal
    assert list(problem.pose_radii) == [1.0, 1.4, 1.0, 1.4, 1.4, 1.4, 1.4]
    graphs = problem.graph()
    assert graphs.query(1, 5, 0, obj=1).ok  # the big disc on the copy of the small start
    assert not graphs.query(1, 5, 1 << 0, obj=1).ok  # not while the small disc is there
    assert Problem(gap(1.0 + 0.0)).copy_of == {}  # equal sizes: no copies


def test_a_buffer_serves_the_discs_that_fit_there() -> None:
    graphs = Problem(two_alcoves()).graph()
    assert graphs.query(0, NARROW, 0, obj=0).ok  # the small disc fits the narrow alcove
    assert not graphs.query(1, NARROW, 0, obj=1).ok  # the big one does not
    assert graphs.query(1, WIDE, 0, obj=1).ok
    assert not (graphs.reachable_poses(1, 0, obj=1) >> NARROW) & 1
    assert (graphs.reachable_poses(0, 0, obj=0) >> NARROW) & 1


def test_a_big_disc_never_parks_on_a_small_discs_pose() -> None:
    graphs = Problem(two_alcoves()).graph()
    # the small disc's start would hold the big disc (the corridor is 4 high), but its
    # circle in every graph is the small disc's: the big one may not stand there
    assert not graphs.query(1, 0, 0, obj=1).ok
    assert graphs.query(0, 3, 0, obj=0).ok  # a small disc may use a big one's goal


def test_overlaps_are_exact_per_pair_of_discs() -> None:
    inst = parse_instance(
        {
            "format": "rearrangement-instance/2",
            "workspace": {"width": 20, "height": 10},
            "radii": [0.5, 2.0],
            "starts": [[2, 2], [10, 5]],
            "goals": [[2, 8], [16, 5]],
            "buffers": [[7.4, 5]],
        }
    )
    graphs = Problem(inst).graph()
    buffer, start_1 = 4, 1
    # a buffer counts with the largest radius: it may overlap the big disc's start (2.6 apart)
    assert (graphs.pose_overlaps()[buffer] >> start_1) & 1
    # but the small disc parked there does not (0.5 + 2 < 2.6), the big one would
    assert not graphs.discs_overlap(0, buffer, 1, start_1)
    assert graphs.discs_overlap(1, buffer, 0, 2) is False  # far from the small disc's goal
    assert graphs.discs_overlap(0, 0, 1, 0)  # two discs on one pose
