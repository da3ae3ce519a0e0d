"""draw_plan: one arrowed path per move, buffer moves dashed with a parked outline."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from vizhelpers import close, read_rgb, rgb255

from rearrange.plan import Plan
from rearrange.viz import draw_plan, object_colors, render_to_file, still_figure
from rearrange.viz.layout import data_to_pixel


def test_paths_arrows_and_buffer_marks(swap_plan: Plan) -> None:
    fig, ax = plt.subplots()
    try:
        art = draw_plan(ax, swap_plan, legend=True)
        cols = object_colors(swap_plan.instance.n)
        assert len(art.paths) == len(art.arrows) == len(art.steps) == 4
        assert art.buffer_move == [False, True, False, False]
        assert len(art.parked) == 1 and art.parked[0].center == (3.0, 6.5)
        styles = [line.get_linestyle() for line in art.paths]
        assert styles[0] == styles[2] == styles[3] == "-" and styles[1] != "-"
        for move, line, arrow in zip(swap_plan.moves, art.paths, art.arrows, strict=True):
            assert line.get_color() == pytest.approx(cols[move.object])
            xy = line.get_xydata()
            r = swap_plan.instance.radius
            start, end = np.asarray(move.path[0]), np.asarray(move.path[-1])
            # the line runs from near the current centre to near the new one, along the path,
            # stopping short of both so that the discs' numbers stay readable
            assert 0 < np.linalg.norm(xy[0] - start) <= 0.5 * r + 1e-9
            assert 0 < np.linalg.norm(xy[-1] - end) <= 0.5 * r + 1e-9
            assert tuple(arrow.xy) == pytest.approx(xy[-1])  # the head ends the line
        assert [t.get_text() for t in art.steps] == ["1", "2", "3", "4"]
        assert ax.get_legend() is not None
    finally:
        plt.close(fig)


def test_draw_plan_without_instance_adds_only_paths(swap_plan: Plan) -> None:
    fig, ax = plt.subplots()
    try:
        art = draw_plan(ax, swap_plan, show_instance=False, steps=False)
        assert art.instance is None and not art.steps
        assert len(ax.lines) == 4
    finally:
        plt.close(fig)


def test_png_shows_the_paths_in_object_colours(swap_plan: Plan, tmp_path: Path) -> None:
    img = read_rgb(render_to_file(swap_plan, tmp_path / "plan.png"))
    ax = still_figure(swap_plan).axes[0]
    cols = [rgb255(c) for c in object_colors(3)]
    # move 4 runs (3, 6.5) -> (6, 6.5) -> (6, 4): a blue line at (4.2, 6.5) and (6, 5.2)
    for x, y in [(4.2, 6.5), (6.0, 5.2)]:
        c, r = data_to_pixel(ax, x, y)
        window = img[r - 2 : r + 3, c - 2 : c + 3].reshape(-1, 3)
        assert any(close(p, cols[0], 10) for p in window), (x, y)
    # nothing is drawn where no path goes
    c, r = data_to_pixel(ax, 4.2, 1.5)
    assert not any(close(p, cols[0], 60) for p in img[r - 2 : r + 3, c - 2 : c + 3].reshape(-1, 3))


def test_svg_has_one_element_per_disc_goal_and_move(swap_plan: Plan, tmp_path: Path) -> None:
    text = render_to_file(swap_plan, tmp_path / "plan.svg").read_text()
    assert text.lstrip().startswith("<?xml")
    ids = re.findall(r'id="([a-z]+)-(\d+)"', text)
    count = {k: sum(1 for name, _ in ids if name == k) for k in ("start", "goal", "move", "parked")}
    assert count == {"start": 3, "goal": 3, "move": 4, "parked": 1}
