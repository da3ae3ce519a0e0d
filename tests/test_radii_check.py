"""The exact checker with discs of different sizes: r_i + r_j per pair, r_i from the walls."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.check import check_moves, check_plan
from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.instance.radii import pair_tolerances, tolerance_for
from rearrange.plan import Plan, PlanMove


def gap_instance(mover_radius: float) -> Instance:
    """Two discs of radius 1.5 at (10, 2) and (10, 8): the gap between them is 3 wide."""
    return Instance.model_validate(
        {
            "workspace": {"width": 20, "height": 10},
            "radii": [1.5, 1.5, mover_radius],
            "starts": [[10, 2], [10, 8], [3, 5]],
            "goals": [[10, 2], [10, 8], [17, 5]],
        }
    )


def straight_through(inst: Instance) -> list[PlanMove]:
    return [PlanMove(object=2, path=[(3, 5), (10, 5), (17, 5)])]


def test_a_small_disc_passes_a_gap_a_big_one_cannot() -> None:
    small = gap_instance(1.0)
    assert check_moves(small, straight_through(small)).solved
    big = gap_instance(2.0)
    v = check_moves(big, straight_through(big)).violation
    assert v is not None and v.kind == "collision" and v.object == 2 and v.segment == 0
    assert v.found == pytest.approx(3.0) and v.needed == pytest.approx(3.5)
    assert "at least 3.5 (radius 2 + radius 0) is needed" in v.message


def test_exactly_the_sum_of_the_radii_is_valid_and_just_under_is_not() -> None:
    inst = gap_instance(1.5)  # 1.5 + 1.5 = 3: touching both blockers in the middle
    assert check_moves(inst, straight_through(inst)).solved
    inst = gap_instance(1.5 + 1e-6)
    v = check_moves(inst, straight_through(inst)).violation
    assert v is not None and v.needed == pytest.approx(3.0 + 1e-6)


def test_tolerances_follow_the_radius_and_a_pair_takes_the_smaller_discs() -> None:
    inst = gap_instance(1.0)
    np.testing.assert_allclose(tolerance_for(inst, np.array([1.0, 2.0])), [1e-7, 2e-7])
    assert tolerance_for(inst, 1.0) == inst.tolerance == max(1e-7 * 1.0, 8 * math.ulp(20.0))
    tol = pair_tolerances(inst, 2.0, np.array([1.0, 3.0]))
    np.testing.assert_allclose(tol, [1e-7, 2e-7])
    uniform = gap_instance(1.5)  # three discs of radius 1.5
    assert uniform.radius == 1.5 and tolerance_for(uniform, 1.5) == uniform.tolerance


def test_a_small_discs_overlap_is_judged_at_its_own_tolerance() -> None:
    """An overlap of 5e-7 is within a radius-10 disc's tolerance (1e-6) alone, not a pair's."""
    inst = Instance.model_validate(
        {
            "workspace": {"width": 100, "height": 100},
            "radii": [10.0, 1.0, 10.0],
            "starts": [[20, 20], [60, 60], [50, 20]],
            "goals": [[20, 20], [60, 60], [50, 20]],
        }
    )
    big_pair = [PlanMove(object=2, path=[(50, 20), (40 - 5e-7, 20)])]
    assert check_moves(inst, big_pair, require_goals=False).valid
    small_pair = [PlanMove(object=2, path=[(50, 20), (60, 49 + 5e-7)])]
    v = check_moves(inst, small_pair, require_goals=False).violation
    assert v is not None and v.kind == "collision"


def test_each_disc_keeps_its_own_radius_from_the_walls() -> None:
    inst = Instance.model_validate(
        {
            "workspace": {"width": 20, "height": 10},
            "radii": [1.0, 2.0],
            "starts": [[3, 3], [15, 5]],
            "goals": [[3, 8], [15, 5]],
        }
    )
    along_the_wall = [PlanMove(object=0, path=[(3, 3), (1, 3), (1, 8), (3, 8)])]
    assert check_moves(inst, along_the_wall).solved  # 1 from the wall: the small disc's radius
    inst_big = Instance.model_validate({**inst.to_json_dict(), "radii": [2.0, 1.0]})
    v = check_moves(inst_big, along_the_wall).violation
    assert v is not None and v.kind == "workspace" and v.segment == 0
    assert v.needed == 2.0 and "at least 2 (the radius) is needed" in v.message


def test_a_solved_mixed_plan_checks_through_check_plan() -> None:
    inst = gap_instance(1.0)
    plan = Plan(instance=inst, planner="by-hand", status="solved", moves=straight_through(inst))
    assert check_plan(plan).solved


def test_equal_radii_keep_the_uniform_messages() -> None:
    inst = gap_instance(1.5 + 1e-6)
    same = Instance.model_validate({**inst.to_json_dict(), "radii": [1.6, 1.6, 1.6]})
    v = check_moves(same, straight_through(same)).violation
    assert v is not None and "(2 x radius)" in v.message


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    target=st.tuples(
        st.floats(-2, 22, allow_subnormal=False), st.floats(-2, 12, allow_subnormal=False)
    ),
    via=st.tuples(st.floats(0, 20, allow_subnormal=False), st.floats(0, 10, allow_subnormal=False)),
    mover=st.integers(0, 5),
)
def test_verdict_matches_an_independent_oracle(
    seed: int, target: tuple[float, float], via: tuple[float, float], mover: int
) -> None:
    """One two-segment move among discs of different sizes: the checker agrees with shapely."""
    inst = generate_instance(6, 0.25, width=20, height=10, seed=seed, radii_spread=(0.5, 1.5))
    radii = inst.radii
    r = radii[mover]

    def tol(radius: float) -> float:  # radius-relative, floored at 8 ulp of the largest coordinate
        return max(1e-7 * radius, 8 * math.ulp(20.0))

    start = inst.starts[mover]
    path = [start, via, target]
    report = check_moves(inst, [PlanMove(object=mover, path=path)], require_goals=False)
    pts = np.asarray(path)  # the rectangle is convex: test the vertices against the sides
    inside = bool(np.all(pts >= r - tol(r)) and np.all(pts <= np.array([20, 10]) - r + tol(r)))
    line = shapely.LineString(path)
    clear = all(
        line.distance(shapely.Point(p)) >= r + radii[j] - tol(min(r, radii[j]))
        for j, p in enumerate(inst.starts)
        if j != mover
    )
    assert report.valid == (inside and clear), report.summary()
