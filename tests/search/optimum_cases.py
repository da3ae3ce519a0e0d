"""Hand-made instances whose optimum is known (the lower bound's hand cases)."""

from __future__ import annotations

import math

from rearrange.instance import Instance


def make(width: float, height: float, starts, goals, radius: float = 1.0) -> Instance:
    return Instance.model_validate(
        {
            "workspace": {"width": width, "height": height},
            "radius": radius,
            "starts": [list(p) for p in starts],
            "goals": [list(p) for p in goals],
        }
    )


def open_swap() -> Instance:
    """Two discs exchanging places with room to park one: optimum 3."""
    return make(10, 10, [(3, 5), (7, 5)], [(7, 5), (3, 5)])


def ring(k: int = 6, spread: float = 3.0) -> Instance:
    """``k`` discs on a circle, each taking the next one's place: optimum ``k + 1``."""
    pts = [
        (10 + spread * math.cos(2 * math.pi * i / k), 10 + spread * math.sin(2 * math.pi * i / k))
        for i in range(k)
    ]
    return make(20, 20, pts, pts[1:] + pts[:1])


def chain(n: int) -> Instance:
    """Each disc's goal is the next one's start; the last goes to free space: optimum ``n``."""
    starts = [(2 + 2.5 * i, 5) for i in range(n)]
    goals = [*starts[1:], (2 + 2.5 * n, 5)]
    return make(4 + 2.5 * n, 10, starts, goals)
