"""What a picture shows: an instance or a plan, told apart by the file's ``format`` field.

Plans are read with :mod:`rearrange.plan` when it is available; until then a small local
reader builds an object with the same attributes the drawing code uses (``instance``,
``planner``, ``status``, ``moves`` of ``object`` and ``path``, ``stats``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from rearrange.instance import INSTANCE_FORMAT, Instance, InstanceError, parse_instance

PLAN_FORMAT = "rearrangement-plan/1"


class MoveLike(Protocol):
    """One transfer: ``object`` index and its polyline ``path`` (first point = current centre)."""

    object: int
    path: Any


class PlanLike(Protocol):
    """What the drawing code needs of a plan."""

    instance: Instance
    moves: Any
    planner: str
    status: Any


@dataclass(frozen=True)
class _Move:
    object: int
    path: list[tuple[float, float]]


@dataclass(frozen=True)
class _Plan:
    instance: Instance
    planner: str
    status: str
    moves: list[_Move]
    stats: dict[str, Any] = field(default_factory=dict)


def _parse_plan_locally(data: dict[str, Any]) -> _Plan:
    """Minimal plan reader used only while :mod:`rearrange.plan` is not installed."""
    if "instance" not in data:
        raise InstanceError("missing field 'instance'")
    instance = parse_instance(data["instance"])
    moves_raw = data.get("moves", [])
    if not isinstance(moves_raw, list):
        raise InstanceError("moves must be a list")
    moves = []
    for k, m in enumerate(moves_raw):
        if not isinstance(m, dict) or "object" not in m or "path" not in m:
            raise InstanceError(f"moves[{k}] needs 'object' and 'path'")
        obj = m["object"]
        if isinstance(obj, bool) or not isinstance(obj, int) or not 0 <= obj < instance.n:
            raise InstanceError(f"moves[{k}].object must be an object index 0..{instance.n - 1}")
        path = m["path"]
        if not isinstance(path, list) or len(path) < 2:
            raise InstanceError(f"moves[{k}].path needs at least 2 points")
        pts = []
        for i, p in enumerate(path):
            if (
                not isinstance(p, list)
                or len(p) != 2
                or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in p)
            ):
                raise InstanceError(f"moves[{k}].path[{i}] must be a pair [x, y]")
            pts.append((float(p[0]), float(p[1])))
        moves.append(_Move(obj, pts))
    return _Plan(
        instance=instance,
        planner=str(data.get("planner", "")),
        status=str(data.get("status", "solved")),
        moves=moves,
        stats=dict(data.get("stats", {})),
    )


def parse_source(data: Any) -> Instance | PlanLike:
    """An instance or a plan from decoded JSON, chosen by its ``format`` field."""
    if not isinstance(data, dict):
        raise InstanceError("expected a JSON object with a 'format' field")
    fmt = data.get("format")
    if fmt == INSTANCE_FORMAT:
        return parse_instance(data)
    if fmt == PLAN_FORMAT:
        try:
            from rearrange.plan import parse_plan
        except ImportError:
            return _parse_plan_locally(data)
        return parse_plan(data)
    if fmt is None:
        raise InstanceError(
            f"missing field 'format' (expected {INSTANCE_FORMAT!r} or {PLAN_FORMAT!r})"
        )
    raise InstanceError(f"unknown format {fmt!r}: expected {INSTANCE_FORMAT!r} or {PLAN_FORMAT!r}")


def load_source(path: str | Path) -> Instance | PlanLike:
    """Read an instance or plan file; raise :class:`InstanceError` naming the problem."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as err:
        raise InstanceError(f"cannot read {p}: {err.strerror or err}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InstanceError(f"{p} is not valid JSON: {err}") from None
    try:
        return parse_source(data)
    except InstanceError as err:
        raise InstanceError(f"{p}: {err}") from None


def is_plan(source: object) -> bool:
    """True for a plan (anything with ``instance`` and ``moves``), False for an instance."""
    return not isinstance(source, Instance) and hasattr(source, "moves")
