"""`rearrange` core sub-commands: ``generate``, ``check``, ``schema`` and ``graph``.

Exit codes: 0 success; 1 ``check`` found a violation; 2 bad input (unreadable or invalid
file, bad flag value, unreachable density), always with one line on stderr.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from rearrange.cli.app import app, emit, fail, load_source


def _write_or_print(text: str, output: Path | None) -> None:
    from rearrange.instance import write_text_atomic

    if output is None:
        emit(text)
    else:
        write_text_atomic(output, text + "\n")  # OutputError -> one line, exit 2 (cli.main)


@app.command()
def generate(
    objects: Annotated[int, typer.Option("--objects", "-n", help="Number of discs (>= 1).")],
    density: Annotated[
        float, typer.Option("--density", "-d", help="sum of pi*r_i^2 / area, in (0, 1).")
    ],
    width: Annotated[float, typer.Option(help="Workspace width.")] = 1000.0,
    height: Annotated[float, typer.Option(help="Workspace height.")] = 1000.0,
    buffers: Annotated[int, typer.Option(help="Candidate buffers to sample (>= 0).")] = 0,
    seed: Annotated[int, typer.Option(help="Random seed (>= 0).")] = 0,
    radii: Annotated[
        str | None,
        typer.Option(
            metavar="MIN:MAX",
            help="Discs of different sizes: radii uniform in [MIN, MAX] times the mean.",
        ),
    ] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write here instead of stdout.")
    ] = None,
) -> None:
    """Generate a random instance the way the paper does (same seed, same file)."""
    from rearrange.generation import GenerationError, generate_instance

    if objects < 1:
        fail(f"--objects must be >= 1, got {objects}")
    if not (math.isfinite(density) and 0 < density < 1):
        fail(f"--density must be in (0, 1), got {density:g}")
    for name, v in (("--width", width), ("--height", height)):
        if not (math.isfinite(v) and v > 0):
            fail(f"{name} must be a finite number > 0, got {v:g}")
    if buffers < 0:
        fail(f"--buffers must be >= 0, got {buffers}")
    if seed < 0:
        fail(f"--seed must be >= 0, got {seed}")
    spread = None if radii is None else parse_spread(radii)
    try:
        inst = generate_instance(
            objects, density, width, height, n_buffers=buffers, seed=seed, radii_spread=spread
        )
    except GenerationError as err:
        fail(str(err))
    _write_or_print(inst.dumps(), output)


def parse_spread(text: str) -> tuple[float, float]:
    """``MIN:MAX`` of ``--radii`` as two finite numbers with ``0 < MIN <= MAX``, else fail."""
    lo_text, sep, hi_text = text.partition(":")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        lo = hi = math.nan
    if not sep or not (math.isfinite(lo) and math.isfinite(hi)):
        fail(f"--radii expects MIN:MAX (two numbers, e.g. 0.5:1.5), got {text!r}")
    if not 0 < lo <= hi:
        fail(f"--radii needs 0 < MIN <= MAX, got {text!r}")
    return lo, hi


@app.command()
def check(
    plan: Annotated[Path, typer.Argument(help="A rearrangement-plan/1 JSON file.")],
    instance: Annotated[
        Path | None,
        typer.Option(
            "--instance",
            help="Check against this instance file, not just the copy the plan carries "
            "(a plan whose copy differs from it is invalid).",
        ),
    ] = None,
) -> None:
    """Replay a plan against the exact geometry: exit 0 if valid, 1 with the first violation."""
    from rearrange.check import check_plan, instance_difference
    from rearrange.instance import load_instance
    from rearrange.plan import load_plan

    the_plan = load_plan(plan)  # PlanError -> one line, exit 2 (cli.main)
    if instance is not None:
        original = load_instance(instance)
        difference = instance_difference(the_plan.instance, original)
        if difference is not None:
            emit(f"invalid plan: it was not made for {instance}: {difference}")
            raise typer.Exit(1)
    report = check_plan(the_plan)
    emit(report.summary())
    if not report.valid:
        raise typer.Exit(1)


@app.command()
def schema(
    kind: Annotated[str, typer.Argument(help="Which format: instance or plan.")],
) -> None:
    """Print the JSON Schema of the instance or plan format."""
    from rearrange.schema import SCHEMA_FILES, schema_text

    if kind not in SCHEMA_FILES:
        fail(f"unknown schema {kind!r}: choose one of {', '.join(SCHEMA_FILES)}")
    emit(schema_text(kind), end="")  # type: ignore[arg-type]


@app.command()
def graph(
    instance: Annotated[
        Path | None, typer.Argument(help="A rearrangement-instance/1 JSON file.")
    ] = None,
    example: Annotated[
        str | None, typer.Option(help="Use a built-in example instead of a file.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for machines.")] = False,
) -> None:
    """Build the region graph of an instance and print its size and build time."""
    from rearrange.problem import Problem

    inst = load_source(instance, example)
    g = Problem(inst).graph()
    info = {
        "objects": inst.n,
        "poses": int(g.n_poses),
        "faces": int(g.n_faces),
        "adjacencies": int(g.n_adjacencies),
        "build_seconds": float(g.build_seconds),
    }
    if as_json:
        emit(json.dumps(info))
        return
    emit(
        f"{info['faces']} faces, {info['adjacencies']} adjacencies, {info['poses']} poses "
        f"({inst.n} objects), built in {1000 * info['build_seconds']:.1f} ms"
    )
