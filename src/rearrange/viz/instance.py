"""Draw an instance: workspace, holes, goal outlines, disc centres, numbers, buffer marks."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, PathPatch
from matplotlib.text import Text
from shapely.geometry import Polygon

from rearrange.instance import Instance
from rearrange.viz import style
from rearrange.viz.shapes import polygon_patch

# drawing order, bottom to top
Z_WORKSPACE = 0.0
Z_HOLES = 0.5
Z_REGIONS = 1.0
Z_ADJACENCY = 1.5
Z_GOAL_LABELS = 2.0
Z_BUFFERS = 2.2
Z_PATHS = 3.0
Z_DISCS = 4.0
Z_GOALS = 4.5  # goal outlines above discs: a goal under another object's disc stays visible
Z_LABELS = 7.0
Z_MOVING = 7.5


@dataclass
class InstanceArtists:
    """The artists :func:`draw_instance` added, so callers (the animation) can move them."""

    workspace: PathPatch
    holes: list[PathPatch] = field(default_factory=list)
    goals: list[Circle] = field(default_factory=list)
    goal_labels: list[Text] = field(default_factory=list)
    discs: list[Circle] = field(default_factory=list)
    labels: list[Text] = field(default_factory=list)
    buffers: Line2D | None = None


def set_workspace_view(ax: Axes, instance: Instance, pad: float = 0.0) -> None:
    """Equal aspect, limits on the workspace's bounding box (plus ``pad``), no axis frame."""
    x0, y0, x1, y1 = instance.workspace_polygon.bounds
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()


def radius_in_points(ax: Axes, radius: float) -> float:
    """How many typographic points a length ``radius`` in data units spans on ``ax`` now."""
    ax.apply_aspect()
    p0 = ax.transData.transform((0.0, 0.0))
    p1 = ax.transData.transform((radius, 0.0))
    return float(abs(p1[0] - p0[0]) * 72.0 / ax.figure.dpi)


def label_fontsize(ax: Axes, radius: float, n: int) -> float:
    """A font size that fits object numbers up to ``n - 1`` inside a disc of ``radius``."""
    digits = len(str(max(n - 1, 0)))
    size = radius_in_points(ax, radius) * (1.1, 0.9, 0.7, 0.55)[min(digits, 4) - 1]
    return float(np.clip(size, 2.5, 16.0))


def draw_workspace(ax: Axes, instance: Instance) -> tuple[PathPatch, list[PathPatch]]:
    """The workspace polygon (filled, outlined) and its holes (filled grey, hatched)."""
    poly = instance.workspace_polygon
    ws = polygon_patch(
        Polygon(poly.exterior),
        facecolor=style.WORKSPACE_FACE,
        edgecolor=style.WORKSPACE_EDGE,
        linewidth=1.5,
        zorder=Z_WORKSPACE,
        gid="workspace",
    )
    ax.add_patch(ws)
    holes = []
    for k, ring in enumerate(poly.interiors):
        hole = polygon_patch(
            Polygon(ring),
            facecolor=style.HOLE_FACE,
            edgecolor=style.WORKSPACE_EDGE,
            linewidth=1.2,
            hatch="///",
            zorder=Z_HOLES,
            gid=f"hole-{k}",
        )
        ax.add_patch(hole)
        holes.append(hole)
    return ws, holes


def draw_free_space(ax: Axes, instance: Instance) -> PathPatch:
    """The outline of the free space (where disc centres may be), dotted."""
    patch = polygon_patch(
        instance.free_space,
        fill=False,
        edgecolor=style.FREE_SPACE_EDGE,
        linestyle=":",
        linewidth=0.8,
        zorder=Z_HOLES,
        gid="free-space",
    )
    ax.add_patch(patch)
    return patch


def draw_instance(
    ax: Axes,
    instance: Instance,
    *,
    colors: Sequence[style.RGBA] | None = None,
    positions: np.ndarray | Sequence[Sequence[float]] | None = None,
    numbers: bool = True,
    goals: bool = True,
    buffers: bool = True,
    extra_buffers: np.ndarray | None = None,
    free_space: bool = False,
    disc_alpha: float = 1.0,
    set_view: bool = True,
) -> InstanceArtists:
    """Draw ``instance`` on a matplotlib ``ax`` and return the artists added.

    Starts are filled discs, one colour per object; goals are dashed outlines in the same
    colour; object numbers sit on the discs (and, smaller, inside the goals); candidate
    buffers (the instance's and ``extra_buffers``) are small grey crosses.  ``positions``
    puts the discs somewhere else than the starts (an intermediate arrangement).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from rearrange.instance import load_instance
    >>> fig, ax = plt.subplots()                                 # doctest: +SKIP
    >>> draw_instance(ax, load_instance("swap.instance.json"))   # doctest: +SKIP
    """
    n = instance.n
    cols = list(colors) if colors is not None else style.object_colors(n)
    if len(cols) < n:
        raise ValueError(f"colors has {len(cols)} entries for {n} objects")
    centres = np.asarray(instance.starts if positions is None else positions, float).reshape(-1, 2)
    if len(centres) != n:
        raise ValueError(f"positions has {len(centres)} centres for {n} objects")
    if set_view:
        set_workspace_view(ax, instance)
    radii = instance.radii  # each disc at its own size
    r = min(radii)  # labels and buffer marks: sized for the smallest disc
    ws, holes = draw_workspace(ax, instance)
    art = InstanceArtists(workspace=ws, holes=holes)
    if free_space:
        draw_free_space(ax, instance)
    fontsize = label_fontsize(ax, r, n)
    if goals:
        for i, (x, y) in enumerate(instance.goals):
            c = Circle(
                (x, y),
                radii[i],
                fill=False,
                edgecolor=cols[i],
                linestyle=(0, (3, 2)),
                linewidth=1.6,
                zorder=Z_GOALS,
                gid=f"goal-{i}",
            )
            ax.add_patch(c)
            art.goals.append(c)
            if numbers:
                t = ax.text(
                    x,
                    y,
                    str(i),
                    color=cols[i],
                    fontsize=fontsize * 0.75,
                    ha="center",
                    va="center",
                    zorder=Z_GOAL_LABELS,
                    alpha=0.9,
                )
                art.goal_labels.append(t)
    if buffers:
        pts = [np.asarray(instance.buffers, float).reshape(-1, 2)]
        if extra_buffers is not None:
            pts.append(np.asarray(extra_buffers, float).reshape(-1, 2))
        b = np.vstack(pts)
        (line,) = ax.plot(
            b[:, 0],
            b[:, 1],
            linestyle="none",
            marker="x",
            markersize=max(3.0, min(9.0, radius_in_points(ax, r) * 0.6)),
            markeredgewidth=1.4,
            color=style.BUFFER_MARK,
            zorder=Z_BUFFERS,
            gid="buffers",
        )
        art.buffers = line
    for i, (x, y) in enumerate(centres):
        disc = Circle(
            (x, y),
            radii[i],
            facecolor=cols[i],
            edgecolor=style.darker(cols[i]),
            linewidth=1.0,
            alpha=disc_alpha,
            zorder=Z_DISCS,
            gid=f"start-{i}",
        )
        ax.add_patch(disc)
        art.discs.append(disc)
        if numbers:
            t = ax.text(
                x,
                y,
                str(i),
                color=style.text_color_on(cols[i]),
                fontsize=fontsize,
                fontweight="bold",
                ha="center",
                va="center_baseline",
                zorder=Z_LABELS,
            )
            art.labels.append(t)
    return art
