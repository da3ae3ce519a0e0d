"""JSON Schemas of the instance and plan formats, generated from the pydantic models.

The committed copies under ``schemas/`` are these exact texts (a test keeps them equal), so
other tools can validate files without importing this package.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from rearrange.instance import INSTANCE_FORMAT, INSTANCE_FORMAT_RADII, Instance
from rearrange.plan import PLAN_FORMAT, Plan

SchemaKind = Literal["instance", "plan"]

#: File name of each committed schema under ``schemas/``.
SCHEMA_FILES: dict[str, str] = {
    "instance": "rearrangement-instance-2.schema.json",
    "plan": "rearrangement-plan-1.schema.json",
}

_MODELS: dict[str, tuple[type, str, str]] = {
    "instance": (
        Instance,
        f"{INSTANCE_FORMAT} or {INSTANCE_FORMAT_RADII}",
        "A disc rearrangement instance",
    ),
    "plan": (Plan, PLAN_FORMAT, "A plan for a disc rearrangement instance"),
}


def json_schema(kind: SchemaKind) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the ``instance`` or ``plan`` format."""
    if kind not in _MODELS:
        raise ValueError(f"unknown schema {kind!r}: choose instance or plan")
    model, fmt, title = _MODELS[kind]
    schema = model.model_json_schema(mode="validation")  # type: ignore[attr-defined]
    head = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": f"https://rearrange.invalid/schemas/{SCHEMA_FILES[kind]}",
        "title": f"{title} ({fmt})",
    }
    schema.pop("title", None)
    instance = schema if kind == "instance" else schema["$defs"]["Instance"]
    _require_format(instance)
    _one_radius_field(instance)
    for sub in [schema, *schema.get("$defs", {}).values()]:
        if "description" in sub:  # class docstrings: keep the summary, drop the doctests
            sub["description"] = sub["description"].split("\n\nExamples")[0]
    return {**head, **schema}


def _require_format(schema: dict[str, Any]) -> None:
    """Files must state their format (the Python models default it)."""
    if "format" in schema.get("properties", {}):
        schema["required"] = ["format", *(r for r in schema.get("required", []) if r != "format")]


def _one_radius_field(schema: dict[str, Any]) -> None:
    """``radius`` (a positive number) or ``radii`` (positive numbers, format ``/2``), not both."""
    props = schema["properties"]
    for key in ("radius", "radii"):
        props[key].pop("default", None)
    props["radius"].update(type="number", exclusiveMinimum=0)
    props["radii"].update(type="array", items={"type": "number", "exclusiveMinimum": 0}, minItems=1)
    schema["oneOf"] = [{"required": ["radius"]}, {"required": ["radii"]}]
    schema["if"] = {"properties": {"format": {"const": INSTANCE_FORMAT}}}
    schema["then"] = {"not": {"required": ["radii"]}}


def schema_text(kind: SchemaKind) -> str:
    """The schema as the exact text of the committed file (2-space indent, final newline)."""
    return json.dumps(json_schema(kind), indent=2, sort_keys=False) + "\n"
