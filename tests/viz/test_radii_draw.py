"""Pictures of discs of different sizes: every disc, goal and parked outline at its radius."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rearrange.instance import parse_instance
from rearrange.plan import Plan, PlanMove
from rearrange.viz import draw_instance, draw_plan, still_figure

MIXED = parse_instance(
    {
        "format": "rearrangement-instance/2",
        "workspace": {"width": 20, "height": 10},
        "radii": [1.5, 0.5, 2.5],
        "starts": [[3, 3], [10, 5], [16, 6]],
        "goals": [[3, 7], [12, 2], [8, 5]],
    }
)


def test_discs_and_goals_are_drawn_at_their_own_radius() -> None:
    fig, ax = plt.subplots()
    try:
        art = draw_instance(ax, MIXED)
        assert [c.radius for c in art.discs] == [1.5, 0.5, 2.5]
        assert [c.radius for c in art.goals] == [1.5, 0.5, 2.5]
    finally:
        plt.close(fig)


def test_a_parked_disc_keeps_its_size() -> None:
    plan = Plan(
        instance=MIXED,
        planner="hand",
        status="timeout",
        moves=[
            PlanMove(object=2, path=[(16, 6), (16, 3)]),
            PlanMove(object=1, path=[(10, 5), (12, 2)]),
        ],
    )
    fig, ax = plt.subplots()
    try:
        art = draw_plan(ax, plan)
        assert [c.radius for c in art.parked] == [2.5]
        assert np.allclose(art.parked[0].center, (16, 3))
    finally:
        plt.close(fig)


def test_title_gives_the_radius_spread() -> None:
    fig = still_figure(MIXED)
    try:
        assert "3 objects, radii 0.5 to 2.5" in [t.get_text() for t in fig.texts]
    finally:
        plt.close(fig)
