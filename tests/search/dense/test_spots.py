"""Spot candidates: the face boxes that let the scan skip faces next to a chosen spot."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from rearrange.generation import generate_instance
from rearrange.problem import Problem
from rearrange.search.dense.spots import _face_boxes, _frame_map, _NearSpots


def _score(p, goals_left, walk_lines, here, reach, r):
    """The spot score of one point, written out plainly (the reference for ``scores``)."""
    reach = 2 * r if reach is None else reach
    cost = 0.0
    if len(goals_left):
        d = np.hypot(goals_left[:, 0] - p[0], goals_left[:, 1] - p[1])
        cost += 2.0 * float((d < reach).sum())
    if walk_lines is not None and not walk_lines.is_empty:
        near = walk_lines.distance(shapely.Point(p))
        cost += max(0.0, 1.0 - near / (2 * r))
    cost += 0.02 * float(np.hypot(*(p - here))) / r
    return cost


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.4, 5), (12, 0.3, 2)])
def test_every_drawn_point_of_a_face_lies_in_its_box(n, density, seed):
    graph = Problem(generate_instance(n, density, seed=seed)).graph()
    near = _NearSpots(_frame_map(graph), 1.0, np.zeros((0, 2)))
    boxes = _face_boxes(graph._sub)
    for f in range(graph.n_faces):
        poly = graph.face_polygon(f)
        if poly.is_empty:
            continue
        x0, y0, x1, y1 = boxes[f]
        pts = near._into(np.asarray(poly.exterior.coords))
        assert (pts[:, 0] >= x0 - 1e-9).all() and (pts[:, 0] <= x1 + 1e-9).all()
        assert (pts[:, 1] >= y0 - 1e-9).all() and (pts[:, 1] <= y1 + 1e-9).all()


def test_a_face_counts_as_covered_only_when_all_of_it_is_within_r():
    graph = Problem(generate_instance(10, 0.4, seed=5)).graph()
    r = float(generate_instance(10, 0.4, seed=5).radius)
    covered = 0
    boxes = _face_boxes(graph._sub)
    for f in range(graph.n_faces):
        poly = graph.face_polygon(f)
        if poly.is_empty:
            continue
        spot = poly.representative_point()
        near = _NearSpots(_frame_map(graph), r, np.array([[spot.x, spot.y]]))
        pts = np.asarray(poly.exterior.coords)
        inside = bool((np.hypot(pts[:, 0] - spot.x, pts[:, 1] - spot.y) < r).all())
        if near.covers(boxes[f]):
            covered += 1
            assert inside, f
    assert covered > 0


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.4, 5), (12, 0.3, 2)])
def test_the_scan_in_one_pass_answers_as_face_by_face_and_point_by_point(n, density, seed):
    # covers_all / _all_clear give the scan's answers for every face / kept spot at once
    from rearrange.search.dense.spots import SpotMaker

    inst = generate_instance(n, density, seed=seed)
    graph = Problem(inst).graph()
    r = float(inst.radius)
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = inst.free_space.bounds
    pts = rng.uniform((x0, y0), (x1, y1), (40, 2))
    near = _NearSpots(_frame_map(graph), r, pts)
    boxes = _face_boxes(graph._sub)
    every = near.covers_all(boxes)
    assert every.tolist() == [near.covers(b) for b in boxes]
    assert every.any() and not every.all()
    assert near.covers(boxes[0], since=len(pts)) is False  # no spot after the last
    maker = SpotMaker(inst.free_space, r, 10)
    centres = np.asarray(inst.starts, dtype=float).reshape(-1, 2)
    spots = [tuple(p) for p in pts] + [tuple(centres[0] + (0.05 * r, 0.0)), tuple(centres[1])]
    clear = maker._all_clear(spots, centres).tolist()
    assert clear == [maker.clear(p, centres) for p in spots]
    assert True in clear and False in clear


def test_scores_in_one_pass_are_the_scores_one_by_one():
    import shapely

    from rearrange.search.dense.spots import SpotMaker

    inst = generate_instance(12, 0.3, seed=2)
    r = float(inst.radius)
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = inst.free_space.bounds
    pts = rng.uniform((x0, y0), (x1, y1), (30, 2))
    goals = np.asarray(inst.goals, dtype=float).reshape(-1, 2)
    starts = np.asarray(inst.starts, dtype=float).reshape(-1, 2)
    lines = shapely.multilinestrings(shapely.linestrings(np.stack([starts, goals], axis=1)))
    maker = SpotMaker(inst.free_space, r, 10)
    for reach, radius in ((None, None), (r + np.full(len(goals), 0.7 * r), 0.7 * r)):
        every = maker.scores(pts, goals, lines, starts[0], reach, radius)
        one = [_score(p, goals, lines, starts[0], reach, radius or r) for p in pts]
        assert every == one  # the very same floats
    assert maker.scores(pts[:0], goals, lines, starts[0]) == []
