"""Pictures: instances, region graphs, plans as stills and animations.

Every drawing function takes a matplotlib ``Axes`` and composes with a user's own figures;
:func:`render_to_file` writes a finished picture (``.png``, ``.svg``, ``.pdf``, ``.gif``,
``.mp4``) and is what the ``rearrange render`` command uses.  Rendering is off-screen (Agg).
"""

from rearrange.viz.animate import AnimationError, Timeline, animate_plan, plan_timeline
from rearrange.viz.instance import InstanceArtists, draw_instance
from rearrange.viz.plan import PlanArtists, draw_plan, plan_legend_handles
from rearrange.viz.regions import RegionArtists, draw_regions
from rearrange.viz.render import SUFFIXES, RenderError, check_output, render_to_file, still_figure
from rearrange.viz.source import load_source, parse_source
from rearrange.viz.style import object_colors

__all__ = [
    "SUFFIXES",
    "AnimationError",
    "InstanceArtists",
    "PlanArtists",
    "RegionArtists",
    "RenderError",
    "Timeline",
    "animate_plan",
    "check_output",
    "draw_instance",
    "draw_plan",
    "draw_regions",
    "load_source",
    "object_colors",
    "parse_source",
    "plan_legend_handles",
    "plan_timeline",
    "render_to_file",
    "still_figure",
]
