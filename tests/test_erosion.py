"""Exact erosion of polygon workspaces: sound (no centre closer than r to a wall) and tight
(a disc touching a wall, a hole, a convex or a reflex corner can leave it)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from rearrange.check import check_plan
from rearrange.erosion import erode_polygon
from rearrange.instance import Instance
from rearrange.pipeline import solve_outcome as solve

ROOM = [[0, 0], [12, 0], [12, 8], [0, 8]]
L_ROOM = [[0, 0], [10, 0], [10, 4], [4, 4], [4, 10], [0, 10]]  # reflex corner at (4, 4)


def instance(polygon, starts, goals, holes=(), r=1.0) -> Instance:
    ws = {"polygon": polygon, "holes": [list(h) for h in holes]}
    return Instance.model_validate({"workspace": ws, "radius": r, "starts": starts, "goals": goals})


def solved_and_valid(inst: Instance, planner: str = "dfs_dp") -> None:
    out = solve(inst, planner=planner, time_limit=20, seed=0)
    assert out.plan.status == "solved", out.plan.status
    assert check_plan(out.plan).solved


def test_disc_touching_a_wall_leaves_it() -> None:
    # the repro: dfs_dp said infeasible (the disc was shut in by over-erosion)
    solved_and_valid(instance(ROOM, [[1, 4]], [[6, 4]]))


@pytest.mark.parametrize("planner", ["informed", "clearing"])
def test_other_planners_free_a_disc_touching_a_wall(planner: str) -> None:
    solved_and_valid(instance(ROOM, [[1, 4]], [[6, 4]]), planner)


def test_disc_touching_a_hole_leaves_it() -> None:
    hole = [[5, 3], [7, 3], [7, 5], [5, 5]]
    solved_and_valid(instance(ROOM, [[4, 4], [6, 6]], [[10, 4], [6, 2]], holes=[hole]))


def test_disc_in_a_convex_corner_leaves_it() -> None:
    solved_and_valid(instance(ROOM, [[1, 1]], [[11, 7]]))


def test_disc_touching_a_reflex_corner_leaves_it() -> None:
    d = 1 / math.sqrt(2)  # centre exactly r from the corner (4, 4), on its bisector
    solved_and_valid(instance(L_ROOM, [[4 - d, 4 - d]], [[2, 9]]))


def test_disc_touching_a_hole_corner_leaves_it() -> None:
    hole = [[5, 3], [7, 3], [7, 5], [5, 5]]
    a = math.radians(200.0)  # centre exactly r from the corner (5, 3)
    start = [5 + math.cos(a), 3 + math.sin(a)]
    solved_and_valid(instance(ROOM, [start], [[10, 6]], holes=[hole]))


def test_touching_centres_lie_on_the_free_space() -> None:
    d = 1 / math.sqrt(2)
    pts = np.array([[1.0, 5.0], [4 - d, 4 - d], [1.0, 1.0], [5.0, 1.0]])
    free = erode_polygon(Polygon(L_ROOM), 1.0, pts)
    assert np.all(shapely.distance(free, shapely.points(pts)) <= 1e-12)


def _random_polygon(rng: np.random.Generator, k: int) -> Polygon:
    """A star-shaped polygon round (10, 10) with ``k`` corners (convex and reflex ones)."""
    ang = np.sort(rng.uniform(0, 2 * math.pi, k))
    rad = rng.uniform(4.0, 10.0, k)
    return Polygon(np.stack([10 + rad * np.cos(ang), 10 + rad * np.sin(ang)], axis=1))


@pytest.mark.parametrize("seed", range(12))
def test_erosion_is_sound_and_tight(seed: int) -> None:
    rng = np.random.default_rng(seed)
    ws = _random_polygon(rng, int(rng.integers(5, 12)))
    if not ws.is_valid:
        pytest.skip("self-intersecting sample")
    r = float(rng.uniform(0.3, 1.2))
    free = erode_polygon(ws, r)
    truth = ws.buffer(-r, quad_segs=2048)
    if truth.is_empty:
        assert free.is_empty
        return
    # sound: every boundary vertex of the computed free space is >= r from the walls
    xy = shapely.get_coordinates(free.boundary)
    d = shapely.distance(ws.boundary, shapely.points(xy))
    assert d.min() >= r * (1 - 1e-12)
    assert np.all(shapely.contains_xy(ws, xy[:, 0], xy[:, 1]))
    # tight: the truth (inscribed at 2048 segments per quarter) is lost by less than 1e-4 r
    assert shapely.hausdorff_distance(free, truth) < 1e-4 * r
    assert truth.difference(free.buffer(1e-4 * r)).area == 0.0


def _touching_instance(rng: np.random.Generator, n: int) -> Instance | None:
    """Random polygon, discs sampled on and near its walls (many touching them exactly)."""
    ws = _random_polygon(rng, int(rng.integers(5, 10)))
    if not ws.is_valid:
        return None
    r = 0.8
    free = erode_polygon(ws, r)
    if free.is_empty:
        return None
    ring = free.boundary
    pts: list[np.ndarray] = []
    for _ in range(400):
        if len(pts) == 2 * n:
            break
        if rng.random() < 0.6:  # on the eroded boundary: touching a wall or a corner
            p = np.asarray(ring.interpolate(rng.uniform(0, ring.length)).coords[0])
        else:
            x0, y0, x1, y1 = free.bounds
            p = rng.uniform([x0, y0], [x1, y1])
            if not free.contains(shapely.Point(p)):
                continue
        if all(np.hypot(*(p - q)) >= 2 * r * (1 + 1e-9) for q in pts):
            pts.append(p)
    if len(pts) < 2 * n:
        return None
    try:
        return Instance.model_validate(
            {
                "workspace": {"polygon": np.asarray(ws.exterior.coords)[:-1].tolist()},
                "radius": r,
                "starts": [p.tolist() for p in pts[:n]],
                "goals": [p.tolist() for p in pts[n:]],
            }
        )
    except ValueError:
        return None


@pytest.mark.parametrize("seed", range(10))
def test_plans_in_random_polygons_check_valid(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    inst = None
    while inst is None:
        inst = _touching_instance(rng, int(rng.integers(2, 5)))
    for planner in ("dfs_dp", "informed"):
        out = solve(inst, planner=planner, time_limit=10, seed=0)
        if out.plan.status == "solved":
            assert check_plan(out.plan).solved, planner
        else:
            assert out.plan.status in ("infeasible", "timeout"), out.plan.status
