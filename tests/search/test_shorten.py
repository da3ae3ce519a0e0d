"""Merging detours: shorter plans that still replay on the region graph."""

from __future__ import annotations

import numpy as np
from nm_cases import swap

from rearrange.deadline import Deadline
from rearrange.problem import Move, Problem
from rearrange.search.shorten import replay_ok, shorten_moves


def _swap_graph():
    # buffers 4, 5, 6: above, below and far above the pair
    return Problem(swap(), np.array([[5.0, 8.0], [5.0, 2.0], [2.0, 8.5]])).graph()


def test_a_detour_through_two_buffers_becomes_one_visit():
    graph = _swap_graph()
    moves = [Move(0, 0, 4), Move(0, 4, 6), Move(1, 1, 3), Move(0, 6, 2)]
    assert replay_ok(graph, [0, 1], moves, Deadline.never())
    short = shorten_moves(graph, [0, 1], moves, Deadline.never())
    assert len(short) == 3
    assert replay_ok(graph, [0, 1], short, Deadline.never())
    assert short == [Move(0, 0, 6), Move(1, 1, 3), Move(0, 6, 2)]


def test_a_needless_round_trip_disappears():
    graph = _swap_graph()
    # disc 1 steps out to a buffer and straight back before anything needs it
    moves = [Move(1, 1, 5), Move(1, 5, 1), Move(0, 0, 4), Move(1, 1, 3), Move(0, 4, 2)]
    short = shorten_moves(graph, [0, 1], moves, Deadline.never())
    assert short == [Move(0, 0, 4), Move(1, 1, 3), Move(0, 4, 2)]


def test_a_needed_buffer_visit_stays():
    graph = _swap_graph()
    moves = [Move(0, 0, 4), Move(1, 1, 3), Move(0, 4, 2)]
    assert shorten_moves(graph, [0, 1], moves, Deadline.never()) == moves


def test_an_invalid_move_is_never_introduced_and_a_past_deadline_keeps_the_plan():
    graph = _swap_graph()
    moves = [Move(0, 0, 4), Move(0, 4, 6), Move(1, 1, 3), Move(0, 6, 2)]
    assert shorten_moves(graph, [0, 1], moves, Deadline(0.0)) == moves
    # merging the swap's buffer visit away would send 0 onto 1's place: never accepted
    assert not replay_ok(graph, [0, 1], [Move(0, 0, 2), Move(1, 1, 3)], Deadline.never())
    assert shorten_moves(graph, [0, 1], moves, Deadline.never()) == [
        Move(0, 0, 6),
        Move(1, 1, 3),
        Move(0, 6, 2),
    ]
