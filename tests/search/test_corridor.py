"""Corridors too narrow for two discs to pass: decided exactly, for every planner."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.check import check_plan
from rearrange.instance import Instance, parse_instance
from rearrange.pipeline import solve
from rearrange.planners import planner_names
from rearrange.search.corridor import corridor_axis, corridor_plan


def corridor(
    starts: list[tuple[float, float]],
    goals: list[tuple[float, float]],
    width: float = 10.0,
    height: float = 2.0,
    radius: float = 1.0,
    radii: list[float] | None = None,
) -> Instance:
    """A rectangle instance (``/2`` when ``radii`` is given)."""
    doc = {
        "workspace": {"width": width, "height": height},
        "starts": [list(p) for p in starts],
        "goals": [list(p) for p in goals],
    }
    if radii is None:
        doc |= {"format": "rearrangement-instance/1", "radius": radius}
    else:
        doc |= {"format": "rearrangement-instance/2", "radii": list(radii)}
    return parse_instance(doc)


# a shelf exactly one disc deep: the free space is a segment, of zero area
SHELF = corridor([(1, 1), (3, 1)], [(5, 1), (7, 1)])
SWAP = corridor([(1, 1), (3, 1)], [(3, 1), (1, 1)])


@pytest.mark.parametrize("planner", planner_names())
def test_every_planner_solves_a_shelf_one_disc_deep(planner: str) -> None:
    plan = solve(SHELF, planner, time_limit=10)
    assert plan.status == "solved"
    assert len(plan.moves) == 2  # each disc once: the fewest
    assert check_plan(plan).solved


@pytest.mark.parametrize("planner", planner_names())
def test_every_planner_proves_a_swap_in_a_corridor_infeasible(planner: str) -> None:
    plan = solve(SWAP, planner, time_limit=10)
    assert plan.status == "infeasible" and not plan.moves


def test_the_answer_names_the_discs_out_of_order() -> None:
    answer = corridor_plan(SWAP)
    assert answer is not None and answer.status == "infeasible"
    assert "disc 0 by start, disc 1 by goal" in answer.message


def test_a_vertical_corridor_and_discs_of_different_sizes() -> None:
    tall = corridor([(1, 1), (1, 3), (1, 5)], [(1, 25), (1, 27), (1, 29)], width=2, height=30)
    assert corridor_axis(tall) == 1
    plan = solve(tall, time_limit=10)
    assert plan.status == "solved" and check_plan(plan).solved
    mixed = corridor(
        [(1, 1), (4, 1.5), (7, 0.6)],
        [(9, 2), (13, 1.5), (19.4, 2.4)],
        width=20,
        height=3,
        radii=[1, 1.5, 0.6],
    )
    assert corridor_axis(mixed) == 0  # 3 < 2 * (0.6 + 1)
    plan = solve(mixed, "dfs_dp", time_limit=10)
    assert plan.status == "solved" and len(plan.moves) == 3 and check_plan(plan).solved


def test_wide_enough_for_two_discs_is_no_corridor() -> None:
    assert corridor_axis(corridor([(1, 1), (3, 1)], [(5, 1), (7, 1)], height=4.0)) is None
    assert corridor_axis(corridor([(1, 1)], [(5, 1)], height=4.5)) is None


def test_a_single_disc_on_a_shelf_one_disc_deep() -> None:
    plan = solve(corridor([(1, 1)], [(9, 1)]), "dfs_dp", time_limit=10)
    assert plan.status == "solved" and len(plan.moves) == 1 and check_plan(plan).solved


def test_staggered_discs_closer_than_the_one_dimensional_test_go_to_the_planners() -> None:
    # height 3.5 r: discs pass no one, but a staggered pair is only 1.8 apart along x, so
    # the sufficient straight-move test moves neither; the planners decide instead
    inst = corridor([(1, 1), (2.8, 2.5)], [(1.2, 1), (3.0, 2.5)], height=3.5)
    assert corridor_axis(inst) == 0 and corridor_plan(inst) is None
    plan = solve(inst, time_limit=20)
    assert plan.status == "solved" and check_plan(plan).solved


@pytest.mark.parametrize("seed", range(25))
def test_random_corridors_agree_with_the_order_rule(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    height = float(rng.uniform(2.0, 3.9))
    lane = height / 2

    def row() -> list[tuple[float, float]]:
        gaps = rng.uniform(2.0, 4.0, size=n)
        xs = 1.0 + np.cumsum(gaps) - gaps[0]
        return [(float(x), lane) for x in xs]

    starts, goals = row(), row()
    swap = rng.random() < 0.4
    if swap:  # two neighbours exchange goals: the order changes
        k = int(rng.integers(0, n - 1))
        goals[k], goals[k + 1] = goals[k + 1], goals[k]
    width = max(p[0] for p in starts + goals) + 1.0
    inst = corridor(starts, goals, width=width, height=height)
    planner = str(rng.choice(planner_names()))
    plan = solve(inst, planner, time_limit=10)
    if swap:
        assert plan.status == "infeasible"
    else:
        assert plan.status == "solved" and check_plan(plan).solved
        moved = sum(1 for s, g in zip(starts, goals, strict=True) if s != g)
        assert len(plan.moves) == moved


@pytest.mark.parametrize("planner", ["dfs_dp", "informed"])
def test_a_time_limit_too_short_for_the_corridor_is_a_timeout(planner: str) -> None:
    plan = solve(SHELF, planner, time_limit=1e-9)
    assert plan.status == "timeout" and not plan.moves
