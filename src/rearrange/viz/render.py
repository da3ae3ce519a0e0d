"""Render an instance or a plan to a file: ``.png``/``.svg``/``.pdf`` stills, ``.gif``/``.mp4``.

This is what ``rearrange render`` and ``rearrange solve --render`` call.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from rearrange.instance import Instance, OutputError, check_writable
from rearrange.viz import style
from rearrange.viz.animate import AnimationError, animate_plan, plan_timeline
from rearrange.viz.instance import draw_instance
from rearrange.viz.layout import make_layout
from rearrange.viz.moves import buffer_ends, buffer_flags
from rearrange.viz.plan import draw_plan, plan_legend_handles
from rearrange.viz.source import PlanLike, is_plan, load_source

STILL_SUFFIXES = (".png", ".svg", ".pdf")
ANIMATION_SUFFIXES = (".gif", ".mp4")
SUFFIXES = STILL_SUFFIXES + ANIMATION_SUFFIXES
TITLE_PX = 34
LEGEND_PX = 30
COLORBAR_PX = 80


class RenderError(AnimationError):
    """A picture cannot be made as asked; the message says why (one line)."""


def check_output(out: str | Path) -> str:
    """The lower-case suffix of ``out`` if it is one we can write, else :class:`RenderError`."""
    p = Path(out)
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        shown = f"'{p.suffix}'" if p.suffix else "no suffix"
        raise RenderError(
            f"cannot render to {p.name}: {shown} is not a picture type; "
            "use .png, .svg, .pdf, .gif or .mp4"
        )
    try:
        check_writable(p)
    except OutputError as err:
        raise RenderError(str(err)) from None
    return suffix


def _title(source: Instance | PlanLike) -> str:
    """One line: the instance's name (if it has one), its size, and for a plan its outcome."""
    inst = source.instance if is_plan(source) else source
    name = str(inst.metadata.get("name", ""))
    prefix = f"{name}: " if name else ""
    if not is_plan(source):
        nb = len(inst.buffers)
        extra = f", {nb} candidate buffer{'s' if nb != 1 else ''}" if nb else ""
        size = (
            f"radius {inst.radius:.3g}"
            if inst.radius is not None
            else f"radii {min(inst.radii):.3g} to {max(inst.radii):.3g}"
        )
        return f"{prefix}{inst.n} objects, {size}{extra}"
    status = str(getattr(source.status, "value", source.status))
    parked = sum(buffer_flags(source))
    planner = f"{source.planner}, " if source.planner else ""
    return f"{prefix}{planner}{status}, {len(source.moves)} transfers ({parked} to a buffer)"


def title_fontsize(title: str, width_px: int, dpi: int = 100, largest: float = 12.0) -> float:
    """The font size (points) at which ``title`` fits the picture's width (DejaVu Sans)."""
    per_char_px = 0.62 * dpi / 72  # average advance of DejaVu Sans at 1 pt
    return float(max(5.0, min(largest, (width_px - 24) / (per_char_px * max(len(title), 1)))))


def region_graph_for(source: Instance | PlanLike, obj: int = 0) -> Any:
    """The region graph disc ``obj`` moves in, over the instance's poses (and a plan's buffers).

    With equal discs every disc moves in the same graph; discs of different sizes each move
    in the graph of their radius (:meth:`rearrange.problem.Problem.graph_for`).
    """
    from rearrange.problem import Problem

    inst = source.instance if is_plan(source) else source
    if not 0 <= obj < inst.n:
        raise RenderError(
            f"--regions-for {obj}: the instance has {inst.n} object"
            f"{'s' if inst.n != 1 else ''} (0..{inst.n - 1})"
        )
    if is_plan(source):
        problem = Problem(source.instance, extra_buffers=buffer_ends(source))
    else:
        problem = Problem(source)
    return problem.graph_for(obj)


def still_figure(
    source: Instance | PlanLike,
    *,
    regions: bool = False,
    graph: Any = None,
    width_px: int = 800,
    dpi: int = 100,
    regions_for: int = 0,
) -> Figure:
    """The still picture of an instance or plan as a matplotlib figure (fixed pixel layout).

    ``regions`` draws the region graph underneath (``graph``, or the one disc ``regions_for``
    moves in, built from the source).
    """
    plan = source if is_plan(source) else None
    inst: Instance = plan.instance if plan is not None else source  # type: ignore[union-attr]
    if regions and graph is None:
        graph = region_graph_for(source, regions_for)
    wide = width_px >= 560  # room for the legend in one row
    title = _title(source)
    lay = make_layout(
        inst,
        width_px=width_px,
        dpi=dpi,
        top_px=TITLE_PX,
        bottom_px=(LEGEND_PX if wide else 2 * LEGEND_PX - 8) if plan is not None else 0,
        right_px=COLORBAR_PX if graph is not None else 0,
    )
    fig, ax = lay.fig, lay.ax
    alpha = 1.0
    if graph is not None:
        from rearrange.viz.regions import draw_regions

        reg = draw_regions(ax, graph)
        cb = fig.colorbar(reg.mappable, cax=lay.cax)
        cb.set_label("poses covering the face", fontsize=9)
        cb.ax.tick_params(labelsize=8)
        deepest = max(reg.depths, default=0)
        if deepest <= 12:  # one tick per depth; deeper scales keep matplotlib's ticks
            cb.set_ticks(range(deepest + 1))
        alpha = style.REGION_DISC_ALPHA
    if plan is not None:
        draw_plan(ax, plan, disc_alpha=alpha)
        fig.legend(
            handles=plan_legend_handles(),
            loc="lower center",
            ncol=4 if wide else 2,
            fontsize=9 if wide else 8,
            frameon=False,
            bbox_to_anchor=(0.5, 0.0),
        )
    else:
        draw_instance(ax, inst, disc_alpha=alpha)
    fig.text(
        0.5,
        1 - (TITLE_PX / 2) / lay.height_px,
        title,
        ha="center",
        va="center",
        fontsize=title_fontsize(title, lay.width_px, dpi),
    )
    return fig


def render_to_file(
    source: Instance | PlanLike | str | Path,
    out: str | Path,
    regions: bool = False,
    fps: int = 20,
    duration: float | None = None,
    *,
    width_px: int | None = None,
    dpi: int = 100,
    regions_for: int = 0,
) -> Path:
    """Write a picture of ``source`` (an instance, a plan, or a file of either) to ``out``.

    The suffix of ``out`` picks the kind: ``.png``/``.svg``/``.pdf`` for a still (a plan is
    drawn with its move paths), ``.gif``/``.mp4`` for an animation of a plan (``fps``,
    ``duration``).  ``regions`` draws the region graph underneath (that of disc
    ``regions_for``).  Raises
    :class:`RenderError` (a ``ValueError``) with a one-line reason when it cannot.
    """
    suffix = check_output(out)
    if isinstance(source, str | Path):
        source = load_source(source)
    out = Path(out)
    if suffix in ANIMATION_SUFFIXES:
        if not is_plan(source):
            raise RenderError(
                f"cannot animate an instance into {out.name}: it has no moves; "
                "give a plan, or render the instance to .png, .svg or .pdf"
            )
        try:
            plan_timeline(source, fps, duration)  # refuse a bad frame budget before any work
        except AnimationError as err:
            raise RenderError(str(err)) from None
        graph = region_graph_for(source, regions_for) if regions else None
        try:
            animate_plan(
                source,  # type: ignore[arg-type]
                out,
                fps=fps,
                duration=duration,
                width_px=width_px or 640,
                dpi=dpi,
                graph=graph,
            )
        except RenderError:
            raise
        except AnimationError as err:
            raise RenderError(str(err)) from None
        return out
    fig = still_figure(
        source, regions=regions, width_px=width_px or 800, dpi=dpi, regions_for=regions_for
    )
    tmp = out.with_name(out.name + ".part")
    try:  # through a temporary file: a failure leaves no half-written picture
        fig.savefig(tmp, dpi=dpi, format=suffix[1:], metadata=_metadata(suffix))
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def _metadata(suffix: str) -> dict[str, Any]:
    if suffix == ".png":
        return {"Software": "rearrange"}
    if suffix == ".svg":
        return {"Creator": "rearrange", "Date": None}
    return {"Creator": "rearrange", "CreationDate": None}
