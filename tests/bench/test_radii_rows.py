"""Bench rows and the report carry the radius spread (radius_min, radius_max)."""

from __future__ import annotations

import math

import pytest

from rearrange.bench.report import cell_summary, markdown_summary, prepare
from rearrange.bench.rows import instance_info
from rearrange.bench.store import rows_frame
from rearrange.generation import generate_instance

FILE_SPEC = {"kind": "file"}


def test_uniform_rows_have_equal_ends_and_the_old_columns() -> None:
    inst = generate_instance(8, 0.2, seed=1)
    info = instance_info(inst, FILE_SPEC)
    assert info["radius"] == inst.radius
    assert info["radius_min"] == info["radius_max"] == inst.radius
    assert info["measured_density"] == pytest.approx(0.2)


def test_mixed_rows_have_the_spread_and_the_density_of_all_discs() -> None:
    inst = generate_instance(8, 0.2, seed=1, radii_spread=(0.5, 1.5))
    info = instance_info(inst, FILE_SPEC)
    assert info["radius"] is None
    assert (info["radius_min"], info["radius_max"]) == (min(inst.radii), max(inst.radii))
    assert info["radius_min"] < info["radius_max"]
    assert info["density"] == pytest.approx(0.2) == sum(math.pi * r * r for r in inst.radii) / 1e6


def rows(spread: tuple[float, float]) -> list[dict]:
    return [
        {
            "experiment": "demo",
            "run_key": f"k{i}",
            "instance_id": f"i{i}",
            "n_objects": 10,
            "density": 0.2,
            "planner": "p",
            "status": "solved",
            "time": 0.1,
            "time_limit": 2.0,
            "transfers": 10,
            "additional_actions": 0,
            "buffers_used": 0,
            "seed": 0,
            "radius_min": spread[0] + i,
            "radius_max": spread[1] + i,
        }
        for i in range(2)
    ]


def test_report_cells_carry_the_spread_and_show_it_only_for_mixed_discs() -> None:
    df = prepare(rows_frame(rows((30.0, 70.0))), {})
    s = cell_summary(df)
    assert (s.radius_min.iloc[0], s.radius_max.iloc[0]) == (30.0, 71.0)
    md = markdown_summary(s, "demo", df, {})
    assert "radii |" in md and "| 30 to 71 |" in md
    uniform = prepare(rows_frame(rows((50.0, 50.0))[:1]), {})
    md = markdown_summary(cell_summary(uniform), "demo", uniform, {})
    assert "radii" not in md
