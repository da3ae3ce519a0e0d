"""Figures with a fixed pixel layout: a title band, the workspace axes, optional side bands.

Every picture is laid out in whole pixels (no ``bbox_inches="tight"``), so a data point maps
to a known pixel of the saved file (tests rely on it) and video frames have even sizes.
"""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from rearrange.instance import Instance

PAD_PX = 8


@dataclass
class Layout:
    """A figure, its workspace axes, and the optional colorbar axes."""

    fig: Figure
    ax: Axes
    cax: Axes | None
    width_px: int
    height_px: int


def _round_up(value: float, multiple: int) -> int:
    v = round(value)
    return -(-v // multiple) * multiple


def make_layout(
    instance: Instance,
    *,
    width_px: int = 800,
    dpi: int = 100,
    top_px: int = 0,
    bottom_px: int = 0,
    right_px: int = 0,
    multiple: int = 1,
) -> Layout:
    """A figure ``width_px`` wide whose height fits the workspace's aspect ratio.

    ``top_px``/``bottom_px`` reserve bands for a title or caption and a legend, ``right_px``
    a band for a colorbar; ``multiple`` rounds both pixel sizes up (16 for video frames).
    """
    x0, y0, x1, y1 = instance.workspace_polygon.bounds
    aspect = (y1 - y0) / (x1 - x0)
    width_px = _round_up(width_px, multiple)
    axes_w = width_px - 2 * PAD_PX - right_px
    if axes_w < 16:
        raise ValueError(f"width {width_px} px is too small for the picture")
    axes_h = axes_w * aspect
    height_px = _round_up(axes_h + top_px + bottom_px + 2 * PAD_PX, multiple)
    fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    left = PAD_PX / width_px
    bottom = (bottom_px + PAD_PX) / height_px
    ax = fig.add_axes(
        (left, bottom, axes_w / width_px, (height_px - top_px - bottom_px - 2 * PAD_PX) / height_px)
    )
    cax = None
    if right_px:
        cax = fig.add_axes(
            (
                (width_px - right_px + 10) / width_px,
                bottom + 0.1 * axes_h / height_px,
                14 / width_px,
                0.8 * axes_h / height_px,
            )
        )
    return Layout(fig=fig, ax=ax, cax=cax, width_px=width_px, height_px=height_px)


def data_to_pixel(ax: Axes, x: float, y: float) -> tuple[int, int]:
    """The (column, row) of the saved image pixel holding data point ``(x, y)`` (row 0 = top)."""
    ax.apply_aspect()
    px, py = ax.transData.transform((x, y))
    height = ax.figure.bbox.height
    return int(px), int(height - py)
