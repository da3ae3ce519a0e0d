"""`rearrange` sub-commands ``solve`` and ``planners``.

``solve`` writes a ``rearrangement-plan/1`` file (also for ``infeasible``/``timeout``, with
empty moves) and prints one line: status, transfers, buffers and time.  Exit codes: 0 solved,
1 not solved, 2 bad input (always one line on stderr, never a traceback).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from rearrange.cli.app import app, emit, fail, load_source


def parse_param(text: str) -> tuple[str, Any]:
    """``key=value`` with ``value`` read as JSON when it is JSON (true, 3, 0.5), else a string."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        fail(f"--param expects key=value, got {text!r}")
    raw = raw.strip()
    try:
        value = json.loads(raw)
    except ValueError:
        value = raw
    return key, value


def parse_params(texts: list[str]) -> dict[str, Any]:
    """Every ``--param key=value``; a key given twice is an error (not "the last one wins")."""
    params: dict[str, Any] = {}
    for text in texts:
        key, value = parse_param(text)
        if key in params:
            fail(f"--param {key} is given twice ({params[key]!r} and {value!r}): give it once")
        params[key] = value
    return params


@app.command()
def solve(
    instance: Annotated[
        Path | None, typer.Argument(help="A rearrangement-instance/1 JSON file.")
    ] = None,
    example: Annotated[
        str | None, typer.Option(help="Solve a built-in example instead of a file.")
    ] = None,
    planner: Annotated[
        str | None, typer.Option("--planner", "-p", help="Planner name (see: rearrange planners).")
    ] = None,
    time_limit: Annotated[
        float, typer.Option("--time-limit", "-t", help="Seconds for graph + planning + paths.")
    ] = 30.0,
    seed: Annotated[int, typer.Option(help="Seed of the planner's random generator.")] = 0,
    param: Annotated[
        list[str] | None,
        typer.Option("--param", help="Planner parameter key=value (repeatable)."),
    ] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write the plan here.")
    ] = None,
    render: Annotated[
        Path | None, typer.Option(help="Also draw the plan (.png/.svg/.pdf/.gif/.mp4).")
    ] = None,
) -> None:
    """Plan the rearrangement of an instance and write the plan."""
    from rearrange.instance import check_writable
    from rearrange.pipeline import DEFAULT_PLANNER
    from rearrange.pipeline import solve_outcome as run_solve
    from rearrange.planners.base import PlannerOptionError

    if (instance is None) == (example is None):
        fail("give either an INSTANCE file or --example NAME")
    if not (math.isfinite(time_limit) and time_limit > 0):
        fail(f"--time-limit must be a finite number of seconds > 0, got {time_limit:g}")
    if seed < 0:
        fail(f"--seed must be >= 0, got {seed}")
    if planner is not None and not planner.strip():
        fail("--planner is empty: name a planner (see: rearrange planners)")
    params = parse_params(param or [])
    # a bad output or picture name must not cost a whole solve
    inputs = [instance] if instance is not None else []
    if output is not None:
        check_writable(output, inputs)
    if render is not None:
        from rearrange.viz import RenderError, check_output

        try:
            check_output(render)
        except RenderError as err:
            fail(str(err))
        check_writable(render, inputs)
        if output is not None and check_writable(output) == check_writable(render):
            fail(f"--render and --output are both {output}: give them different names")
    inst = load_source(instance, example)
    name = planner or DEFAULT_PLANNER
    try:
        outcome = run_solve(inst, planner=name, params=params, time_limit=time_limit, seed=seed)
    except KeyError as err:
        fail(str(err.args[0]) if err.args else str(err))
    except PlannerOptionError as err:
        fail(str(err))
    plan = outcome.plan
    if output is not None:
        plan.save(output)  # OutputError -> one line, exit 2 (cli.main)
    st = plan.stats
    line = (
        f"{plan.status}: {st.get('transfers', 0)} transfers{_against_bound(st)}, "
        f"{st.get('buffers_used', 0)} buffers, {st.get('time', 0.0):.3f} s ({name}"
        f", graph {st.get('graph_seconds', 0.0):.3f} s, {st.get('nodes', 0)} nodes)"
    )
    if st.get("message"):
        line += f"; {st['message']}"
    emit(line)
    if render is not None:
        from rearrange.viz import render_to_file

        try:
            render_to_file(plan, render)
        except (OSError, ValueError) as err:
            fail(str(err))
    if plan.status != "solved":
        raise typer.Exit(1)


@app.command()
def planners() -> None:
    """List the planners: name, capabilities, summary, parameters with defaults."""
    from rearrange.pipeline import DEFAULT_PLANNER
    from rearrange.planners import get_planner, planner_names

    for name in planner_names():
        cls = get_planner(name)
        cap = cls.capabilities
        flags = [
            "monotone" if cap.monotone_only else "non-monotone",
            "complete" if cap.complete else "incomplete",
            "optimal" if cap.optimal else "not optimal",
            "any sizes" if cap.mixed_radii else "one size",
        ]
        params = cls.parameters()
        ptext = ", ".join(f"{k}={json.dumps(v)}" for k, v in params.items()) or "none"
        default = " (default)" if name == DEFAULT_PLANNER else ""
        line = f"{name}{default}: [{', '.join(flags)}] {cls.summary}; parameters: {ptext}"
        if cap.notes:
            line += f"; {cap.notes}"
        emit(line)


def _against_bound(stats: dict) -> str:
    """`` (lower bound 30 = 1.27x)`` for a solved plan: how far from optimal it is at most."""
    bound, ratio = stats.get("lower_bound"), stats.get("transfers_per_bound")
    if bound is None or ratio is None:
        return ""
    return f" (lower bound {bound} = {ratio:.2f}x)"
