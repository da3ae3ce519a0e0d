"""draw_regions: faces shaded by depth, adjacency as a graph over face points."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from shapely.geometry import LineString, Polygon, box
from vizhelpers import close, dominant, read_rgb, rgb255

from rearrange.instance import Instance
from rearrange.problem import Problem
from rearrange.viz import draw_regions, render_to_file, still_figure
from rearrange.viz.layout import data_to_pixel
from rearrange.viz.regions import adjacency_polyline, depth_scale, route_inside


def test_faces_coloured_by_depth_and_edges_join_face_points(swap: Instance) -> None:
    g = Problem(swap).graph()
    fig, ax = plt.subplots()
    try:
        art = draw_regions(ax, g)
        assert len(art.faces) == g.n_faces
        assert art.depths == [g.face_depth(f) for f in range(g.n_faces)]
        for f, patch in enumerate(art.faces):
            assert patch.get_facecolor() == pytest.approx(art.mappable.to_rgba(art.depths[f]))
        shades = {tuple(art.mappable.to_rgba(d)) for d in range(max(art.depths) + 1)}
        assert len(shades) == max(art.depths) + 1  # one colour per depth
        segs = art.adjacency.get_segments()
        assert len(segs) == g.n_adjacencies
        pairs = [(f, h) for f in range(g.n_faces) for h in g.neighbors[f] if f < h]
        for (f, h), seg in zip(pairs, segs, strict=True):
            assert seg[0] == pytest.approx(g.face_point(f))
            assert seg[-1] == pytest.approx(g.face_point(h))
        assert art.points.get_xydata().shape == (g.n_faces, 2)
    finally:
        plt.close(fig)


def test_adjacency_edge_goes_through_the_shared_boundary() -> None:
    a, b = box(0, 0, 1, 1), box(1, 0, 2, 1)
    line = adjacency_polyline(a, b, np.array([0.5, 0.2]), np.array([1.5, 0.2]))
    assert line.tolist() == [[0.5, 0.2], pytest.approx([1.0, 0.5]), [1.5, 0.2]]
    apart = adjacency_polyline(a, box(3, 0, 4, 1), np.array([0.5, 0.5]), np.array([3.5, 0.5]))
    assert apart.tolist() == [[0.5, 0.5], [3.5, 0.5]]  # nothing shared: a straight line


def test_routes_stay_inside_non_convex_faces() -> None:
    ell = Polygon([(0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4)])
    a, b = (3.5, 0.5), (0.5, 3.5)  # the straight line would leave the L
    route = route_inside(ell, a, b)
    assert route[0].tolist() == list(a) and route[-1].tolist() == list(b)
    assert len(route) > 2
    assert ell.buffer(1e-6).covers(LineString(route))
    assert LineString(route).length < 7.0  # pulled tight, not a tour of the triangles
    assert route_inside(ell, (0.5, 0.5), (3.5, 0.5)).tolist() == [[0.5, 0.5], [3.5, 0.5]]


def test_l_room_adjacency_never_leaves_the_free_space(lroom: Instance) -> None:
    g = Problem(lroom).graph()
    fig, ax = plt.subplots()
    try:
        art = draw_regions(ax, g)
        room = lroom.free_space.buffer(1e-6 * lroom.size)
        for seg in art.adjacency.get_segments():
            assert room.covers(LineString(seg))
    finally:
        plt.close(fig)


def test_depth_scale_runs_light_to_dark() -> None:
    s = depth_scale(3)
    lum = [sum(s.to_rgba(d)[:3]) for d in range(4)]
    assert lum == sorted(lum, reverse=True)


def test_regions_png_shows_the_deepest_face(swap: Instance, tmp_path: Path) -> None:
    img = read_rgb(render_to_file(swap, tmp_path / "regions.png", regions=True))
    fig = still_figure(swap, regions=True)
    ax = fig.axes[0]
    assert len(fig.axes) == 2  # the workspace and the colorbar
    g = Problem(swap).graph()
    deepest = max(range(g.n_faces), key=g.face_depth)
    assert g.face_depth(deepest) == 4  # the lens where objects 0 and 1 swap
    want = rgb255(depth_scale(4).to_rgba(4))
    col, row = data_to_pixel(ax, 4.5, 5.0)  # inside the lens, away from discs and edges
    assert close(dominant(img, col, row, 0, 3), want)
    col, row = data_to_pixel(ax, 1.5, 1.5)  # depth-0 free space
    assert close(dominant(img, col, row, 0, 3), rgb255(depth_scale(4).to_rgba(0)))
