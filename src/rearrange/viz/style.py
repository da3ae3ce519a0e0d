"""Colours and line styles shared by every picture, so stills and animations agree.

Each object gets one colour (its start disc is filled with it, its goal is a dashed outline of
it); the palettes skip greys so that objects never look like obstacles or buffer marks.

Nothing here picks a matplotlib backend: the pictures this package makes use
``matplotlib.figure.Figure`` with the Agg canvas directly (no pyplot, no screen), so importing
``rearrange.viz`` leaves a user's own backend (a notebook's, a GUI's) alone.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import to_rgba

RGBA = tuple[float, float, float, float]

WORKSPACE_FACE = "#f7f6f1"
WORKSPACE_EDGE = "#3b3b3b"
HOLE_FACE = "#9a9a9a"
HOLE_HATCH_EDGE = "#6e6e6e"
BUFFER_MARK = "#555555"
FREE_SPACE_EDGE = "#b0b0b0"
HIGHLIGHT_EDGE = "#111111"
ADJACENCY_EDGE = "#c0392b"
REGION_CMAP = "Blues"
CAPTION_COLOR = "#222222"
PROGRESS_COLOR = "#4c72b0"
#: Disc opacity over a region graph, so the faces under the discs stay visible.
REGION_DISC_ALPHA = 0.45

# tab10 / tab20 without their grey entries
_TAB10 = [i for i in range(10) if i != 7]
_TAB20 = [i for i in range(20) if i not in (14, 15)]


def object_colors(n: int) -> list[RGBA]:
    """One distinct colour per object.

    Up to 9 objects use tab10 (no grey), up to 18 tab20 (no greys); more are spread over the
    ``turbo`` colormap in golden-ratio steps, so objects with neighbouring numbers get far
    apart colours while the whole set still covers the map evenly.

    Examples
    --------
    >>> len(object_colors(3)), object_colors(3)[0] != object_colors(3)[1]
    (3, True)
    """
    if n <= 0:
        return []
    if n <= len(_TAB10):
        cmap = colormaps["tab10"]
        return [tuple(cmap(i)) for i in _TAB10[:n]]  # type: ignore[misc]
    if n <= len(_TAB20):
        cmap = colormaps["tab20"]
        return [tuple(cmap(i)) for i in _TAB20[:n]]  # type: ignore[misc]
    cmap = colormaps["turbo"]
    steps = np.mod(np.arange(n) * 0.6180339887498949, 1.0)
    return [tuple(cmap(0.05 + 0.9 * x)) for x in steps]  # type: ignore[misc]


def text_color_on(color: RGBA | str) -> str:
    """Black or white, whichever reads better on a background of ``color``."""
    r, g, b, _ = to_rgba(color)
    luminance = 0.2126 * r + 0.7152 * g + 0.0722 * b
    return "black" if luminance > 0.5 else "white"


def darker(color: RGBA | str, factor: float = 0.65) -> RGBA:
    """``color`` scaled towards black (for disc edges)."""
    r, g, b, a = to_rgba(color)
    return (r * factor, g * factor, b * factor, a)
