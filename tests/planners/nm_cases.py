"""Hand-made instances for the non-monotone planner tests (shared by their test modules)."""

from __future__ import annotations

import math

from rearrange.instance import Instance


def make(workspace: dict, radius: float, starts, goals, buffers=()) -> Instance:
    return Instance.model_validate(
        {
            "workspace": workspace,
            "radius": radius,
            "starts": [list(p) for p in starts],
            "goals": [list(p) for p in goals],
            "buffers": [list(p) for p in buffers],
        }
    )


def swap() -> Instance:
    """Two discs swapping places in open space: optimum 3 transfers."""
    return make({"width": 10, "height": 10}, 1.0, [(3, 5), (7, 5)], [(7, 5), (3, 5)])


def ring(k: int = 6, spread: float = 3.0) -> Instance:
    """``k`` discs on a circle, each moving to the next one's place: optimum ``k + 1``."""
    pts = [
        (10 + spread * math.cos(2 * math.pi * i / k), 10 + spread * math.sin(2 * math.pi * i / k))
        for i in range(k)
    ]
    return make({"width": 20, "height": 20}, 1.0, pts, pts[1:] + pts[:1])


def two_swaps() -> Instance:
    """Two independent swaps far apart: optimum 2 buffers, 6 transfers."""
    return make(
        {"width": 30, "height": 10},
        1.0,
        [(3, 5), (7, 5), (21, 5), (25, 5)],
        [(7, 5), (3, 5), (25, 5), (21, 5)],
    )


def chain() -> Instance:
    """A monotone chain: each disc moves into the place the next one leaves."""
    return make(
        {"width": 14, "height": 10},
        1.0,
        [(2, 5), (4.5, 5), (7, 5)],
        [(4.5, 5), (7, 5), (9.5, 5)],
    )


def corridor_swap() -> Instance:
    """A swap in a corridor one disc wide: no number of buffers helps.

    The corridor is a polygon: the pipeline decides rectangle corridors exactly before any
    planner runs (``rearrange.search.corridor``), and these tests are about the planners' own
    search on a hopeless instance.
    """
    outline = [(0, 0), (10, 0), (10, 2.5), (0, 2.5)]
    return make({"polygon": outline}, 1.0, [(2, 1.25), (8, 1.25)], [(8, 1.25), (2, 1.25)])


def room_with_post() -> Instance:
    """A square room with a square post: a ring corridor one disc wide around it.

    The discs at the middle of the left and right sides swap; one must step aside into a
    corner while the other goes round (3 transfers).
    """
    return make(
        {
            "polygon": [(0, 0), (12, 0), (12, 12), (0, 12)],
            "holes": [[(2.5, 2.5), (9.5, 2.5), (9.5, 9.5), (2.5, 9.5)]],
        },
        1.0,
        [(1.25, 6), (10.75, 6)],
        [(10.75, 6), (1.25, 6)],
        buffers=[(10.75, 10.75)],
    )
