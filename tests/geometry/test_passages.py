"""Passages exactly one disc wide: found, and no planner's 'infeasible' is passed off there."""

from __future__ import annotations

import pytest

from rearrange.geometry.passages import tight_passage
from rearrange.instance import parse_instance
from rearrange.pipeline import solve


def dumbbell(neck: float):
    """Two 10 x 10 rooms joined by a corridor ``neck`` wide; one disc (r = 1) crosses."""
    lo, hi = 5 - neck / 2, 5 + neck / 2
    outline = [[0, 0], [10, 0], [10, lo], [20, lo], [20, 0], [30, 0], [30, 10], [20, 10],
               [20, hi], [10, hi], [10, 10], [0, 10]]  # fmt: skip
    return parse_instance(
        {
            "format": "rearrangement-instance/1",
            "workspace": {"polygon": outline},
            "radius": 1,
            "starts": [[5, 5]],
            "goals": [[25, 5]],
        }
    )


def test_a_neck_exactly_one_disc_wide_is_found() -> None:
    assert tight_passage(dumbbell(2.0)) == 1.0
    assert tight_passage(dumbbell(2.5)) is None
    assert tight_passage(dumbbell(1.9)) is None


@pytest.mark.parametrize("planner", ["dfs_dp", "mrs"])
def test_no_false_proof_through_an_exact_neck(planner: str) -> None:
    plan = solve(dumbbell(2.0), planner, time_limit=10)
    assert plan.status == "error"  # honest: the region graph cannot represent the passage
    assert solve(dumbbell(2.5), planner, time_limit=10).status == "solved"
    assert solve(dumbbell(1.9), planner, time_limit=10).status == "infeasible"  # a true proof
