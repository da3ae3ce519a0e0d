"""Helpers for the benchmark-harness tests: small sweeps over the fake planners."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from rearrange.bench.task import Task

FAKES = 'imports = ["rearrange.bench.fakes"]\nsolver = "rearrange.bench.fakes:solve"\n'


def planner_block(name: str, label: str | None = None, params: str | None = None) -> str:
    text = f'[[planners]]\nname = "{name}"\n'
    if label:
        text += f'label = "{label}"\n'
    if params:
        text += f"params = {params}\n"
    return text


@pytest.fixture
def write_config(tmp_path: Path) -> Callable[..., Path]:
    """Write a sweep TOML over the fake planners; returns its path."""

    def write(
        planners: str = planner_block("bench_echo"),
        instances: str = "[[instances]]\nobjects = [3, 4]\ndensity = [0.1]\ncount = 2\n",
        header: str = 'name = "t"\ntime_limit = 0.5\ngrace = 0.5\n',
        fakes: bool = True,
        name: str = "sweep.toml",
    ) -> Path:
        path = tmp_path / name
        path.write_text(header + (FAKES if fakes else "") + planners + instances)
        return path

    return write


def fake_task(planner: str = "bench_echo", **kw: object) -> Task:
    """A task on a tiny generated instance, solved by the harness's stand-in solver."""
    spec = {
        "kind": "generated",
        "id": "n3-d0.1-s0",
        "n_objects": 3,
        "density": 0.1,
        "width": 1000.0,
        "height": 1000.0,
        "buffers": 0,
        "seed": 0,
    }
    spec.update(kw.pop("instance", {}))  # type: ignore[arg-type]
    base: dict = {
        "experiment": "t",
        "instance": spec,
        "planner": planner,
        "label": planner,
        "time_limit": 0.5,
        "grace": 0.5,
        "imports": ("rearrange.bench.fakes",),
        "solver": "rearrange.bench.fakes:solve",
    }
    base.update(kw)
    return Task(**base)
