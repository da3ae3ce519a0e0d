"""The clearing planner on discs of different sizes, and the default planner's hand-over to it.

Every move of disc ``i`` is decided in the region graph of radius ``r_i``; spots are sampled
for the largest and the smallest radius; the plan's problem counts each spot with the radius
of the disc parked on it.  Every plan here passes the exact checker.
"""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.check import check_plan
from rearrange.deadline import Deadline
from rearrange.generation import generate_instance
from rearrange.instance import Instance, parse_instance
from rearrange.pipeline import solve_outcome
from rearrange.planners.base import registered_capabilities
from rearrange.planners.informed import _handover_for
from rearrange.problem import Problem
from rearrange.search.clearing import clearing_plan
from rearrange.search.clearing_radii import SpotsProblem

#: A corridor [5, 24] x [0, 4] with a narrow alcove [5, 7.4] x [4, 7] flush with its left end
#: (it holds discs of radius up to 1.2) and a wide one [14, 18] x [4, 7].
NARROW_AND_WIDE = [
    [5, 0], [24, 0], [24, 4], [18, 4], [18, 7], [14, 7], [14, 4], [7.4, 4], [7.4, 7], [5, 7],
]  # fmt: skip


def big_must_park() -> Instance:
    """The big disc 1 (radius 1.4) blocks the corridor that disc 0 (radius 1) must cross.

    Disc 1 fits only in the wide alcove: parked left of disc 0 or below the narrow alcove it
    traps disc 0 there, and right of its goal it blocks disc 0's goal.
    """
    return parse_instance(
        {
            "format": "rearrangement-instance/2",
            "workspace": {"polygon": NARROW_AND_WIDE},
            "radii": [1.0, 1.4],
            "starts": [[6.2, 2], [11, 1.4]],
            "goals": [[22, 2], [11.3, 1.4]],
        }
    )


def _assert_checked(out) -> None:
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report is not None and out.report.valid and out.report.solved
    assert check_plan(out.plan).solved


@pytest.mark.parametrize(
    ("n", "density", "spread", "seed"),
    [
        (8, 0.3, (0.5, 1.5), 0),
        (8, 0.3, (0.5, 1.5), 1),
        (12, 0.3, (0.8, 1.2), 1),
        (16, 0.25, (0.8, 1.2), 0),
        (20, 0.2, (0.5, 1.5), 1),
        (20, 0.2, (0.5, 1.5), 2),
    ],
    ids=lambda v: str(v),
)
def test_random_mixed_instances_give_checked_plans(n, density, spread, seed) -> None:
    inst = generate_instance(n, density, seed=seed, radii_spread=spread)
    assert inst.radius is None
    out = solve_outcome(inst, "clearing", time_limit=60, seed=seed)
    _assert_checked(out)
    assert out.report.transfers >= n  # every disc leaves its start


def test_the_big_disc_parks_in_the_only_alcove_that_holds_it() -> None:
    inst = big_must_park()
    out = solve_outcome(inst, "clearing", time_limit=60, seed=0)
    _assert_checked(out)
    parked = [m.path[-1] for m in out.plan.moves if m.object == 1][:-1]
    assert parked, "disc 1 must leave the corridor before disc 0 passes"
    # off the corridor's disc-0 lane: in the wide alcove, centre high enough to let disc 0 by
    assert any(14 <= x <= 18 and y >= 3.3 for x, y in parked), parked


def test_spots_count_with_the_radius_of_their_disc() -> None:
    inst = big_must_park()
    found = clearing_plan(inst, Deadline.after(60), np.random.default_rng(0))
    assert found.moves is not None
    problem = found.problem
    assert isinstance(problem, SpotsProblem) and problem.owners
    first = 2 * inst.n
    for k, owner in enumerate(problem.owners):
        assert problem.pose_radii[first + k] == inst.radii[owner]
    plain = Problem(inst)  # without spots: the instance's own poses and copies keep theirs
    assert list(problem.pose_radii[:first]) == list(plain.pose_radii[:first])


def test_mixed_clearing_is_deterministic() -> None:
    inst = generate_instance(8, 0.3, seed=1, radii_spread=(0.5, 1.5))
    a = clearing_plan(inst, Deadline.after(60), np.random.default_rng(3))
    b = clearing_plan(inst, Deadline.after(60), np.random.default_rng(3))
    assert a.moves is not None and a.moves == b.moves


def test_handover_choice() -> None:
    uniform = Problem(generate_instance(6, 0.2, seed=0))
    mixed = Problem(big_must_park())
    for name in ("dense", "clearing", "off"):
        assert _handover_for(uniform, name) == name
    dense_mixed = registered_capabilities("dense").mixed_radii
    assert _handover_for(mixed, "dense") == ("dense" if dense_mixed else "clearing")
    assert _handover_for(mixed, "clearing") == "clearing"
    assert _handover_for(mixed, "off") == "off"


@pytest.mark.parametrize(
    "inst",
    [big_must_park(), generate_instance(8, 0.3, seed=0, radii_spread=(0.5, 1.5))],
    ids=["big_must_park", "n8-d0.3"],
)
def test_informed_hands_over_on_mixed_radii(inst) -> None:
    """With one local search allowed the informed search cannot finish (the plans need
    buffers): the hand-over planner solves it, and the plan checks."""
    out = solve_outcome(inst, "informed", params={"handover_after": 1}, time_limit=60, seed=0)
    _assert_checked(out)
    dense_mixed = registered_capabilities("dense").mixed_radii
    assert out.plan.stats["handed_over"] == ("dense" if dense_mixed else "clearing")
