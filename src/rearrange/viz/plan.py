"""Draw a plan as a still: every move's path with an arrow, buffer moves marked."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from matplotlib import patheffects
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.text import Annotation, Text

from rearrange.viz import style
from rearrange.viz.instance import (
    Z_PATHS,
    InstanceArtists,
    draw_instance,
    label_fontsize,
    radius_in_points,
)
from rearrange.viz.moves import buffer_ends, buffer_flags, path_points, point_along, trim
from rearrange.viz.source import PlanLike

Z_PLAN_PATHS = 5.5  # above the discs, so paths crossing other discs stay visible
GOAL_LINESTYLE = "-"
BUFFER_LINESTYLE = (0, (4, 2.5))


@dataclass
class PlanArtists:
    """The artists :func:`draw_plan` added."""

    instance: InstanceArtists | None
    paths: list[Line2D] = field(default_factory=list)
    arrows: list[Annotation] = field(default_factory=list)
    steps: list[Text] = field(default_factory=list)
    parked: list[Circle] = field(default_factory=list)
    buffer_move: list[bool] = field(default_factory=list)


def draw_move_path(
    ax: Axes,
    points: np.ndarray,
    color: style.RGBA,
    *,
    to_buffer: bool,
    radius: float,
    zorder: float = Z_PLAN_PATHS,
    gid: str | None = None,
) -> tuple[Line2D, Annotation]:
    """One move's polyline (solid to a goal, dashed to a buffer) with an arrow head at its end.

    The line starts and stops ``0.5 radius`` away from the centres so that it points at the
    discs' numbers instead of running through them.
    """
    points = trim(points, 0.5 * radius, 0.5 * radius)
    halo = [patheffects.withStroke(linewidth=4.2, foreground="white", alpha=0.85)]
    (line,) = ax.plot(
        points[:, 0],
        points[:, 1],
        color=color,
        linewidth=2.0,
        linestyle=BUFFER_LINESTYLE if to_buffer else GOAL_LINESTYLE,
        solid_capstyle="round",
        path_effects=halo,
        zorder=zorder,
        gid=gid,
    )
    end = points[-1]
    # the arrow head sits on the last stretch of the path: find a point a little before the end
    total = np.linalg.norm(np.diff(points, axis=0), axis=1).sum() if len(points) > 1 else 0.0
    back = min(0.5 * radius, 0.5 * total) if total > 0 else 0.0
    frac = 1.0 - back / total if total > 0 else 1.0
    tail = point_along(points, frac)
    head = max(7.0, min(16.0, radius_in_points(ax, radius) * 0.8))
    arrow = ax.annotate(
        "",
        xy=(float(end[0]), float(end[1])),
        xytext=tail,
        arrowprops={
            "arrowstyle": "-|>",
            "color": color,
            "linewidth": 1.5,
            "shrinkA": 0,
            "shrinkB": 0,
            "mutation_scale": head,
            "path_effects": halo,
        },
        zorder=zorder + 0.1,
    )
    return line, arrow


def plan_legend_handles() -> list[Artist]:
    """Legend entries explaining the plan symbols (for ``ax.legend`` or ``fig.legend``)."""
    dark = "#333333"
    return [
        Line2D([], [], color=dark, linewidth=2.0, linestyle=GOAL_LINESTYLE, label="move to goal"),
        Line2D(
            [], [], color=dark, linewidth=2.0, linestyle=BUFFER_LINESTYLE, label="move to buffer"
        ),
        Patch(facecolor="none", edgecolor=dark, linestyle="--", label="goal"),
        Line2D(
            [],
            [],
            color=style.BUFFER_MARK,
            marker="x",
            linestyle="none",
            markeredgewidth=1.4,
            label="candidate buffer",
        ),
    ]


def draw_plan(
    ax: Axes,
    plan: PlanLike,
    *,
    colors: Sequence[style.RGBA] | None = None,
    show_instance: bool = True,
    numbers: bool = True,
    steps: bool = True,
    legend: bool = False,
    disc_alpha: float = 1.0,
) -> PlanArtists:
    """Draw ``plan`` on ``ax``: its instance, then every move's path as an arrowed line.

    Moves that end on their object's goal are solid lines; moves that park the object
    elsewhere (buffer moves) are dashed and leave a dotted "parked" disc outline at the
    buffer.  ``steps`` puts the move's number (1-based) at the middle of each path;
    ``disc_alpha`` below 1 lets what is under the discs show (a region graph).
    """
    inst = plan.instance
    cols = list(colors) if colors is not None else style.object_colors(inst.n)
    inst_art = (
        draw_instance(
            ax,
            inst,
            colors=cols,
            numbers=numbers,
            extra_buffers=buffer_ends(plan),
            disc_alpha=disc_alpha,
        )
        if show_instance
        else None
    )
    art = PlanArtists(instance=inst_art)
    flags = buffer_flags(plan)
    fs = label_fontsize(ax, min(inst.radii), max(len(plan.moves) + 1, 2)) * 0.7
    for k, (move, to_buffer) in enumerate(zip(plan.moves, flags, strict=True)):
        pts = path_points(move)
        c = cols[move.object]
        r = inst.radii[move.object]
        if to_buffer:
            parked = Circle(
                tuple(pts[-1]),
                r,
                facecolor=(*c[:3], 0.12),
                edgecolor=c,
                linestyle=":",
                linewidth=1.4,
                zorder=Z_PATHS,
                gid=f"parked-{k}",
            )
            ax.add_patch(parked)
            art.parked.append(parked)
        line, arrow = draw_move_path(ax, pts, c, to_buffer=to_buffer, radius=r, gid=f"move-{k}")
        art.paths.append(line)
        art.arrows.append(arrow)
        art.buffer_move.append(to_buffer)
        if steps:
            mx, my = point_along(pts, 0.5)
            t = ax.text(
                mx,
                my,
                str(k + 1),
                fontsize=max(fs, 6.0),
                ha="center",
                va="center",
                color="#222222",
                zorder=Z_PLAN_PATHS + 0.2,
                bbox={
                    "boxstyle": "circle,pad=0.2",
                    "facecolor": "white",
                    "edgecolor": c,
                    "linewidth": 1.2,
                },
            )
            art.steps.append(t)
    if legend:
        ax.legend(handles=plan_legend_handles(), loc="upper right", fontsize="small")
    return art
