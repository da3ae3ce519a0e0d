"""Object colours: distinct, never grey, readable labels."""

from __future__ import annotations

import colorsys

import pytest

from rearrange.viz.style import darker, object_colors, text_color_on


@pytest.mark.parametrize("n", [1, 3, 9, 10, 18, 19, 40, 100])
def test_colours_are_distinct(n: int) -> None:
    cols = object_colors(n)
    assert len(cols) == n
    assert len({tuple(round(c, 4) for c in col) for col in cols}) == n


@pytest.mark.parametrize("n", [9, 18])
def test_small_palettes_have_no_greys(n: int) -> None:
    for r, g, b, _ in object_colors(n):
        _, _, s = colorsys.rgb_to_hls(r, g, b)
        assert s > 0.15, (r, g, b)


def test_no_objects_no_colours() -> None:
    assert object_colors(0) == []


def test_label_colour_contrasts() -> None:
    assert text_color_on("#000000") == "white"
    assert text_color_on("#ffffff") == "black"
    assert text_color_on("#1f77b4") == "white"  # tab10 blue
    assert text_color_on("#ffdd55") == "black"


def test_darker_keeps_alpha_and_darkens() -> None:
    r, g, b, a = darker((0.5, 0.6, 1.0, 0.7))
    assert a == 0.7 and r < 0.5 and g < 0.6 and b < 1.0


def test_importing_viz_leaves_the_users_backend_alone() -> None:
    import subprocess
    import sys

    code = (
        "import matplotlib, sys; matplotlib.use('svg'); import rearrange.viz; "
        "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["svg", "False"]
