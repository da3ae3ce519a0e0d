"""Instance or plan: told apart by the "format" field, bad files named in one line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rearrange import examples
from rearrange.instance import Instance, InstanceError
from rearrange.viz.source import is_plan, load_source, parse_source


def test_instance_and_plan_files_are_told_apart() -> None:
    inst = load_source(examples.path("swap-and-shift"))
    plan = load_source(examples.path("swap-and-shift", "plan"))
    assert isinstance(inst, Instance) and not is_plan(inst)
    assert is_plan(plan) and len(plan.moves) == 4


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"format": "rearrangement-movie/1"}, "unknown format 'rearrangement-movie/1'"),
        ({"radius": 1}, "missing field 'format'"),
        ([1, 2], "JSON object"),
    ],
)
def test_bad_sources_are_named(data: object, message: str) -> None:
    with pytest.raises(InstanceError, match=message):
        parse_source(data)


def test_unreadable_and_non_json_files(tmp_path: Path) -> None:
    with pytest.raises(InstanceError, match="cannot read"):
        load_source(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InstanceError, match="not valid JSON"):
        load_source(bad)
    broken = tmp_path / "broken.plan.json"
    data = json.loads(examples.path("swap-and-shift", "plan").read_text())
    data["moves"][0]["object"] = 7
    broken.write_text(json.dumps(data))
    with pytest.raises(InstanceError, match=str(broken.name)):
        load_source(broken)
