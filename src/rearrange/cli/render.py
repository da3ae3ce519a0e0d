"""`rearrange render`: pictures of instances and plans (stills and animations).

Exit codes: 0 success; 2 bad input (unreadable or invalid file, unknown format, an output
suffix that is not .png/.svg/.pdf/.gif/.mp4, bad --fps/--duration), with one line on stderr.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from rearrange.cli.app import app, emit, fail, sigterm_raises


@app.command()
def render(
    file: Annotated[
        Path, typer.Argument(help="A rearrangement-instance/1 or /2 or rearrangement-plan/1 file.")
    ],
    output: Annotated[
        Path,
        typer.Option(
            "--output", "-o", help="Picture to write: .png, .svg, .pdf (still), .gif, .mp4."
        ),
    ],
    regions: Annotated[
        bool, typer.Option("--regions", help="Draw the region graph underneath.")
    ] = False,
    regions_for: Annotated[
        int | None,
        typer.Option(
            "--regions-for",
            metavar="OBJ",
            help="With --regions: the graph disc OBJ moves in (default 0; implies --regions).",
        ),
    ] = None,
    fps: Annotated[int, typer.Option(help="Animation frames per second.")] = 20,
    duration: Annotated[
        float | None,
        typer.Option(help="Animation length in seconds (default: a steady pace per path)."),
    ] = None,
    width: Annotated[
        int | None, typer.Option(help="Picture width in pixels (800 still, 640 animated).")
    ] = None,
) -> None:
    """Draw an instance or a plan; a plan to .gif/.mp4 is animated move by move."""
    from rearrange.viz.animate import MAX_FPS
    from rearrange.viz.render import RenderError, check_output, render_to_file
    from rearrange.viz.source import load_source

    try:
        check_output(output)
    except RenderError as err:
        fail(str(err))
    if not 1 <= fps <= MAX_FPS:
        fail(f"--fps must be between 1 and {MAX_FPS}, got {fps}")
    if duration is not None and not (math.isfinite(duration) and duration > 0):
        fail(f"--duration must be a positive number of seconds, got {duration:g}")
    if width is not None and not 64 <= width <= 8000:
        fail(f"--width must be between 64 and 8000 pixels, got {width}")
    source = load_source(file)  # InstanceError -> one line, exit 2 (cli.main)
    try:
        with sigterm_raises():  # SIGTERM runs the clean-up of temporary files too
            render_to_file(
                source,
                output,
                regions=regions or regions_for is not None,
                fps=fps,
                duration=duration,
                width_px=width,
                regions_for=regions_for or 0,
            )
    except RenderError as err:
        fail(str(err))
    except OSError as err:
        fail(f"cannot write {output}: {err.strerror or err}")
    except KeyboardInterrupt:
        fail(f"interrupted: {output} was not written", 130)
    emit(f"wrote {output}")
