"""Move geometry: constant-speed positions, trimming, buffer moves, arrangements."""

from __future__ import annotations

import numpy as np
import pytest

from rearrange.plan import Plan
from rearrange.viz.moves import (
    arrangements,
    buffer_ends,
    buffer_flags,
    path_length,
    point_along,
    sub_path,
    trim,
)

L_PATH = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]])


@pytest.mark.parametrize(
    ("fraction", "expected"),
    [(0.0, (0, 0)), (0.5, (2, 0)), (0.75, (3, 0)), (0.875, (3, 0.5)), (1.0, (3, 1))],
)
def test_point_along_is_by_arc_length(fraction: float, expected: tuple[float, float]) -> None:
    assert point_along(L_PATH, fraction) == pytest.approx(expected)


def test_point_along_degenerate_paths() -> None:
    assert point_along(np.array([[1.0, 2.0]]), 0.3) == (1.0, 2.0)
    assert point_along(np.array([[1.0, 2.0], [1.0, 2.0]]), 0.3) == (1.0, 2.0)


def test_trim_cuts_both_ends_along_the_path() -> None:
    t = trim(L_PATH, 0.5, 0.5)
    assert path_length(t) == pytest.approx(3.0)
    assert t.tolist() == [[0.5, 0.0], [3.0, 0.0], [3.0, 0.5]]  # keeps the corner
    assert path_length(trim(L_PATH, 10.0, 10.0)) == pytest.approx(4.0 / 3.0)  # a third left
    assert trim(L_PATH, 0.0, 0.0) is L_PATH


def test_sub_path_between_arc_lengths() -> None:
    assert sub_path(L_PATH, 1.0, 2.0).tolist() == [[1.0, 0.0], [2.0, 0.0]]
    assert sub_path(L_PATH, 2.5, 3.5).tolist() == [[2.5, 0.0], [3.0, 0.0], [3.0, 0.5]]


def test_buffer_moves_of_the_example(swap_plan: Plan) -> None:
    assert buffer_flags(swap_plan) == [False, True, False, False]
    assert buffer_ends(swap_plan).tolist() == [[3.0, 6.5]]


def test_arrangements_replay_to_the_goals(swap_plan: Plan) -> None:
    arr = arrangements(swap_plan)
    assert len(arr) == len(swap_plan.moves) + 1
    assert arr[0].tolist() == [list(p) for p in swap_plan.instance.starts]
    assert arr[2][0].tolist() == [3.0, 6.5]  # object 0 parked after move 2
    assert arr[-1].tolist() == [list(p) for p in swap_plan.instance.goals]
