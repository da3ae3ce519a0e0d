"""Plans: the ``rearrangement-plan/1`` format, a replayable record of a planner's answer.

A plan carries the whole instance it solves, the planner's name, how the run ended
(``status``), the transfers as polylines of the moving disc's centre, and statistics.  Each
move's first point is the disc's current centre and its last point the disc's new centre;
:func:`rearrange.check.check_plan` replays the moves against the exact geometry.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from rearrange.instance import (
    INSTANCE_FORMATS,
    Instance,
    InstanceError,
    Point,
    _finite_point,
    decode_json,
    format_validation_error,
    parse_instance,
    read_text,
    write_text_atomic,
)

PLAN_FORMAT = "rearrangement-plan/1"

PlanStatus = Literal["solved", "infeasible", "timeout", "error"]


class PlanError(InstanceError):
    """A plan (or the file holding it) is invalid; the message says why."""


class PlanMove(BaseModel):
    """One transfer: ``object`` slides along ``path`` (at least two ``[x, y]`` points)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    object: int = Field(ge=0, description="Index of the moving object")
    path: list[Point] = Field(
        min_length=2,
        description="Polyline of the disc's centre: its current centre first, its new centre last",
    )

    @field_validator("object", mode="before")
    @classmethod
    def _check_object(cls, v: Any) -> Any:
        if isinstance(v, bool) or not isinstance(v, int | np.integer):
            raise ValueError(f"object must be an integer object index, got {v!r}")
        return int(v)

    @field_validator("path", mode="before")
    @classmethod
    def _check_path(cls, v: Any) -> Any:
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if not isinstance(v, list | tuple):
            raise ValueError("path must be a list of [x, y] points")
        if len(v) < 2:
            raise ValueError(
                f"path has {len(v)} point(s): it needs the current centre and the new centre"
            )
        return [_finite_point(p, f"path[{i}]") for i, p in enumerate(v)]

    def points(self) -> np.ndarray:
        """The path as an array ``(m, 2)``."""
        return np.asarray(self.path, dtype=float)


class Plan(BaseModel):
    """A planner's answer to an instance (format ``rearrangement-plan/1``).

    ``status`` is ``solved`` (the moves take every disc to its goal), ``infeasible`` (the
    planner's search space holds no solution), ``timeout`` or ``error``; unsolved plans may
    carry the moves found so far, or none.

    Examples
    --------
    >>> from rearrange.instance import Instance
    >>> inst = Instance.model_validate({"workspace": {"width": 10, "height": 10},
    ...     "radius": 1, "starts": [[2, 2]], "goals": [[8, 8]]})
    >>> plan = Plan(instance=inst, planner="by-hand", status="solved",
    ...             moves=[PlanMove(object=0, path=[(2, 2), (8, 8)])])
    >>> plan.transfers
    1
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    format: Literal["rearrangement-plan/1"] = PLAN_FORMAT
    instance: Instance = Field(description="The whole instance the plan solves")
    planner: str = Field(description="Name of the planner that made the plan")
    status: PlanStatus = Field(description="How the planner's run ended")
    moves: list[PlanMove] = Field(
        default_factory=list, description="The transfers, in order, replayed from the starts"
    )
    stats: dict[str, Any] = Field(
        default_factory=dict, description="Run statistics (time, nodes, transfers, ...)"
    )

    @field_validator("status", mode="before")
    @classmethod
    def _plain_status(cls, v: Any) -> Any:
        return str(v.value) if hasattr(v, "value") else v  # accept the Status enum

    @field_validator("stats", mode="before")
    @classmethod
    def _plain_stats(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            raise ValueError("stats must be an object")
        return _jsonable(v)

    @model_validator(mode="after")
    def _check_objects(self) -> Plan:
        n = self.instance.n
        for k, move in enumerate(self.moves):
            if move.object >= n:
                raise ValueError(
                    f"moves[{k}].object is {move.object} but the instance has {n} objects "
                    f"(0..{n - 1})"
                )
        return self

    @property
    def transfers(self) -> int:
        """Number of moves."""
        return len(self.moves)

    def to_json_dict(self) -> dict[str, Any]:
        """The plan as the JSON-ready dictionary of the file format."""
        return self.model_dump(mode="json")

    def dumps(self) -> str:
        """The plan as JSON text (deterministic; no NaN or infinity)."""
        return json.dumps(self.to_json_dict(), indent=2, allow_nan=False)

    def save(self, path: str | Path) -> None:
        """Write the plan file (atomically; :class:`OutputError` if it cannot)."""
        write_text_atomic(path, self.dumps() + "\n")


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars/arrays made plain and non-finite floats made ``None``."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def parse_plan(data: Any) -> Plan:
    """Validate a decoded JSON value as a plan; raise :class:`PlanError` naming the problem."""
    if not isinstance(data, dict):
        raise PlanError(f"a plan must be a JSON object, got {type(data).__name__}")
    if "format" not in data:
        raise PlanError(f"missing field 'format' (expected {PLAN_FORMAT!r})")
    if data["format"] in INSTANCE_FORMATS:
        raise PlanError(f"this is an instance ({data['format']!r}), not a plan ({PLAN_FORMAT!r})")
    if data.get("format") == PLAN_FORMAT and isinstance(data.get("instance"), dict):
        try:  # the same checks (and messages) as an instance file, done once
            data = {**data, "instance": parse_instance(data["instance"])}
        except InstanceError as err:
            raise PlanError(f"instance: {err}") from None
    try:
        return Plan.model_validate(data)
    except ValidationError as err:
        raise PlanError(format_validation_error(err, PLAN_FORMAT)) from None


def load_plan(path: str | Path) -> Plan:
    """Read and validate a plan file; raise :class:`PlanError` naming the problem."""
    try:
        data = decode_json(read_text(path), str(path))
    except InstanceError as err:
        raise PlanError(str(err)) from None
    try:
        return parse_plan(data)
    except PlanError as err:
        raise PlanError(f"{path}: {err}") from None
