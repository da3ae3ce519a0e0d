"""The committed JSON Schemas equal what the models generate, and describe the real files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rearrange import examples
from rearrange.schema import SCHEMA_FILES, json_schema, schema_text

SCHEMAS = Path(__file__).resolve().parents[1] / "schemas"


@pytest.mark.parametrize("kind", sorted(SCHEMA_FILES))
def test_committed_schema_equals_generated(kind: str) -> None:
    committed = (SCHEMAS / SCHEMA_FILES[kind]).read_text()
    assert committed == schema_text(kind), (
        f"schemas/{SCHEMA_FILES[kind]} is stale: regenerate it with "
        f"`rearrange schema {kind} > schemas/{SCHEMA_FILES[kind]}`"
    )


def test_schemas_require_the_format_and_forbid_unknown_fields() -> None:
    inst = json_schema("instance")
    assert inst["required"][0] == "format"
    assert inst["properties"]["format"]["enum"] == [
        "rearrangement-instance/1",
        "rearrangement-instance/2",
    ]
    assert inst["additionalProperties"] is False
    plan = json_schema("plan")
    assert plan["properties"]["format"]["const"] == "rearrangement-plan/1"
    assert set(plan["properties"]["status"]["enum"]) == {"solved", "infeasible", "timeout", "error"}
    assert plan["$defs"]["Instance"]["required"][0] == "format"
    assert "Examples" not in json.dumps(plan)


def test_unknown_schema_kind() -> None:
    with pytest.raises(ValueError, match="unknown schema"):
        json_schema("board")  # type: ignore[arg-type]


def test_example_files_use_only_schema_fields() -> None:
    inst_props = set(json_schema("instance")["properties"])
    plan_props = set(json_schema("plan")["properties"])
    for name in examples.names():
        assert set(json.loads(examples.path(name).read_text())) <= inst_props
    for name in examples.names("plan"):
        assert set(json.loads(examples.path(name, "plan").read_text())) <= plan_props
