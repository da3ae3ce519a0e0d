"""What a picture shows: an instance or a plan, told apart by the file's ``format`` field."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

from rearrange.instance import (
    INSTANCE_FORMAT,
    INSTANCE_FORMATS,
    Instance,
    InstanceError,
    decode_json,
    parse_instance,
    read_text,
)
from rearrange.plan import PLAN_FORMAT, parse_plan


class MoveLike(Protocol):
    """One transfer: ``object`` index and its polyline ``path`` (first point = current centre)."""

    object: int
    path: Any


class PlanLike(Protocol):
    """What the drawing code needs of a plan (:class:`rearrange.plan.Plan` has it)."""

    instance: Instance
    moves: Any
    planner: str
    status: Any


def parse_source(data: Any) -> Instance | PlanLike:
    """An instance or a plan from decoded JSON, chosen by its ``format`` field."""
    if not isinstance(data, dict):
        raise InstanceError("expected a JSON object with a 'format' field")
    fmt = data.get("format")
    if fmt in INSTANCE_FORMATS:
        return parse_instance(data)
    if fmt == PLAN_FORMAT:
        return parse_plan(data)
    if fmt is None:
        raise InstanceError(
            f"missing field 'format' (expected {INSTANCE_FORMAT!r} or {PLAN_FORMAT!r})"
        )
    raise InstanceError(f"unknown format {fmt!r}: expected {INSTANCE_FORMAT!r} or {PLAN_FORMAT!r}")


def load_source(path: str | Path) -> Instance | PlanLike:
    """Read an instance or plan file; raise :class:`InstanceError` naming the problem."""
    p = Path(path)
    data = decode_json(read_text(p), str(p))
    try:
        return parse_source(data)
    except InstanceError as err:
        raise InstanceError(f"{p}: {err}") from None


def is_plan(source: object) -> bool:
    """True for a plan (anything with ``instance`` and ``moves``), False for an instance."""
    return not isinstance(source, Instance) and hasattr(source, "moves")
