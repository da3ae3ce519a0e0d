"""draw_instance: composes with a user's axes; the saved picture shows what it should."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.colors import to_rgba
from vizhelpers import close, dominant, read_rgb, rgb255

from rearrange.generation import generate_instance
from rearrange.instance import Instance
from rearrange.viz import draw_instance, object_colors, render_to_file, still_figure, style
from rearrange.viz.layout import data_to_pixel


def radius_px(ax, inst: Instance) -> float:
    x, y = inst.starts[0]
    return data_to_pixel(ax, x + inst.radius, y)[0] - data_to_pixel(ax, x, y)[0]


def test_draws_into_a_users_axes_and_keeps_their_artists(swap: Instance) -> None:
    fig, (left, right) = plt.subplots(1, 2)
    try:
        (mine,) = right.plot([0, 1], [0, 1])
        art = draw_instance(right, swap)
        assert mine in right.lines  # the user's line is still there
        assert len(left.patches) == 0  # the other axes is untouched
        cols = object_colors(swap.n)
        assert [d.get_facecolor() for d in art.discs] == [pytest.approx(c) for c in cols]
        assert [g.get_edgecolor() for g in art.goals] == [pytest.approx(c) for c in cols]
        assert all(g.get_linestyle() != "-" and not g.get_fill() for g in art.goals)
        assert [d.center for d in art.discs] == [tuple(p) for p in swap.starts]
        assert [t.get_text() for t in art.labels] == ["0", "1", "2"]
        assert art.buffers is not None and art.buffers.get_xydata().tolist() == [[10.0, 6.5]]
        assert right.get_xlim() == (0.0, 12.0) and right.get_ylim() == (0.0, 8.0)
    finally:
        plt.close(fig)


def test_positions_and_extra_buffers(swap: Instance) -> None:
    fig, ax = plt.subplots()
    try:
        pos = [[3.0, 6.5], [3.0, 4.0], [9.5, 6.0]]
        art = draw_instance(ax, swap, positions=pos, extra_buffers=np.array([[1.5, 1.5]]))
        assert [d.center for d in art.discs] == [tuple(p) for p in pos]
        assert len(art.buffers.get_xydata()) == 2
        with pytest.raises(ValueError, match="positions has 2 centres for 3 objects"):
            draw_instance(ax, swap, positions=pos[:2])
        with pytest.raises(ValueError, match="colors has 1 entries"):
            draw_instance(ax, swap, colors=[(0, 0, 0, 1)])
    finally:
        plt.close(fig)


def test_png_pixels_show_starts_goals_buffers(swap: Instance, tmp_path: Path) -> None:
    out = render_to_file(swap, tmp_path / "swap.png")
    img = read_rgb(out)
    ax = still_figure(swap).axes[0]
    assert img.shape[:2] == (ax.figure.bbox.height, ax.figure.bbox.width)
    rp = radius_px(ax, swap)
    assert rp > 20
    cols = [rgb255(c) for c in object_colors(swap.n)]
    for i, (x, y) in enumerate(swap.starts):
        col, row = data_to_pixel(ax, x, y)
        # the disc around its number is filled with the object's colour
        assert close(dominant(img, col, row, 0.5 * rp, 0.85 * rp), cols[i]), i
    # goal 2 (free): a dashed outline in object 2's colour, workspace colour inside
    gx, gy = swap.goals[2]
    on_ring = []
    for t in np.linspace(0, 2 * math.pi, 90, endpoint=False):
        c, r = data_to_pixel(ax, gx + swap.radius * math.cos(t), gy + swap.radius * math.sin(t))
        window = img[r - 1 : r + 2, c - 1 : c + 2].reshape(-1, 3)
        on_ring.append(any(close(p, cols[2], 40) for p in window))
    assert 0.4 < np.mean(on_ring) < 0.95  # drawn, and dashed (gaps)
    c, r = data_to_pixel(ax, gx - 0.5 * swap.radius, gy - 0.5 * swap.radius)
    assert close(img[r, c], rgb255(to_rgba(style.WORKSPACE_FACE)))
    # the candidate buffer: a dark grey cross at its centre
    c, r = data_to_pixel(ax, *swap.buffers[0])
    assert close(img[r - 1 : r + 2, c - 1 : c + 2].reshape(-1, 3).min(0), [85, 85, 85], 30)


def test_png_pixels_show_holes_and_outside(lroom: Instance, tmp_path: Path) -> None:
    out = render_to_file(lroom, tmp_path / "l.png", width_px=400)
    img = read_rgb(out)
    ax = still_figure(lroom, width_px=400).axes[0]
    hole = rgb255(to_rgba(style.HOLE_FACE))
    hatch = rgb255(to_rgba(style.WORKSPACE_EDGE))
    c, r = data_to_pixel(ax, 8.5, 3.0)  # the post
    window = img[r - 3 : r + 4, c - 3 : c + 4].reshape(-1, 3)
    assert any(close(p, hole, 6) for p in window)
    assert all(close(p, hole, 100) or close(p, hatch, 100) for p in window)
    c, r = data_to_pixel(ax, 10.0, 10.0)  # outside the L
    assert close(img[r, c], [255, 255, 255])
    c, r = data_to_pixel(ax, 3.0, 3.0)  # inside, away from discs
    assert close(img[r, c], rgb255(to_rgba(style.WORKSPACE_FACE)))


@settings(max_examples=6, deadline=None)
@given(n=st.integers(1, 24), seed=st.integers(0, 10_000))
def test_every_start_shows_its_colour_on_random_instances(n: int, seed: int) -> None:
    inst = generate_instance(n, 0.15, width=900.0, height=600.0, seed=seed)
    fig = still_figure(inst, width_px=480)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    ax = fig.axes[0]
    rp = radius_px(ax, inst)
    cols = [rgb255(c) for c in object_colors(n)]
    for i, (x, y) in enumerate(inst.starts):
        col, row = data_to_pixel(ax, x, y)
        assert close(dominant(img, col, row, 0.5 * rp, 0.85 * rp), cols[i]), (n, seed, i)


def test_without_numbers_the_centre_pixel_has_the_objects_colour(swap: Instance) -> None:
    from rearrange.viz.layout import make_layout

    lay = make_layout(swap, width_px=360)
    draw_instance(lay.ax, swap, numbers=False)
    lay.fig.canvas.draw()
    img = np.asarray(lay.fig.canvas.buffer_rgba())[..., :3]
    for i, (x, y) in enumerate(swap.starts):
        col, row = data_to_pixel(lay.ax, x, y)
        assert close(img[row, col], rgb255(object_colors(swap.n)[i]), 1), i
