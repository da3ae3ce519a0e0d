"""The instance blocks of a sweep file and the instance specs they expand to.

A block is either seeded generation (``objects`` x ``density`` x ``count`` seeds) or instance
files (glob patterns).  Specs are plain picklable dictionaries; generated instances are built
in the run's own process, files travel as text.  Counting needs no listing: a cell's seeds
are a union of ranges.
"""

from __future__ import annotations

import glob
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, field_validator


class GeneratedInstances(BaseModel):
    """Seeded random instances: ``count`` per cell of ``objects`` x ``density``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    objects: list[int] = Field(min_length=1)
    density: list[float] = Field(min_length=1)
    count: int = Field(default=1, ge=1)
    seed: int = Field(default=0, ge=0)
    width: float = Field(default=1000.0, gt=0, allow_inf_nan=False)
    height: float = Field(default=1000.0, gt=0, allow_inf_nan=False)
    buffers: int = Field(default=0, ge=0)

    @field_validator("objects")
    @classmethod
    def _positive_objects(cls, v: list[int]) -> list[int]:
        for i, n in enumerate(v):
            if n < 1:
                raise ValueError(f"objects[{i}] must be at least 1, got {n}")
        return v

    @field_validator("density")
    @classmethod
    def _density_range(cls, v: list[float]) -> list[float]:
        for i, d in enumerate(v):
            if not 0 < d < 1:
                raise ValueError(f"density[{i}] must be between 0 and 1 (exclusive), got {d}")
        return v


class FileInstances(BaseModel):
    """Instance files: glob patterns relative to the config file's folder."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    files: list[str] = Field(min_length=1)


def iter_specs(
    blocks: Iterable[GeneratedInstances | FileInstances], base: Path
) -> Iterator[dict[str, Any]]:
    """Every distinct instance of ``blocks`` as a spec, in the blocks' order."""
    seen: set[str] = set()
    for block in blocks:
        if isinstance(block, GeneratedInstances):
            for n in block.objects:
                for d in block.density:
                    for j in range(block.count):
                        spec = {
                            "kind": "generated",
                            "n_objects": n,
                            "density": d,
                            "width": block.width,
                            "height": block.height,
                            "buffers": block.buffers,
                            "seed": block.seed + j,
                        }
                        spec["id"] = generated_id(spec)
                        if spec["id"] not in seen:
                            seen.add(spec["id"])
                            yield spec
        else:
            for path in expand_files(block.files, base):
                spec = {"kind": "file", "path": str(path), "id": file_id(path, base)}
                # the text travels with the run: cluster nodes need no shared file system
                spec["text"] = path.read_text(encoding="utf-8")
                if spec["id"] not in seen:
                    seen.add(spec["id"])
                    yield spec


def count_specs(blocks: Iterable[GeneratedInstances | FileInstances], base: Path) -> int:
    """How many specs :func:`iter_specs` gives, without listing generated ones."""
    cells: dict[str, list[tuple[int, int]]] = {}
    files: set[str] = set()
    for block in blocks:
        if isinstance(block, GeneratedInstances):
            for n in block.objects:
                for d in block.density:
                    spec = {
                        "n_objects": n,
                        "density": d,
                        "width": block.width,
                        "height": block.height,
                        "buffers": block.buffers,
                        "seed": "*",
                    }
                    ranges = cells.setdefault(generated_id(spec), [])
                    ranges.append((block.seed, block.seed + block.count))
        else:
            files.update(file_id(path, base) for path in expand_files(block.files, base))
    return len(files) + sum(union_length(r) for r in cells.values())


def expand_files(patterns: list[str], base: Path) -> list[Path]:
    out: list[Path] = []
    for pattern in patterns:
        full = pattern if Path(pattern).is_absolute() else str(base / pattern)
        out.extend(Path(p) for p in sorted(glob.glob(full, recursive=True)) if Path(p).is_file())
    return out


def generated_id(spec: dict[str, Any]) -> str:
    ident = f"n{spec['n_objects']}-d{spec['density']:g}-s{spec['seed']}"
    if spec["width"] != 1000.0 or spec["height"] != 1000.0:
        ident += f"-w{spec['width']:g}x{spec['height']:g}"
    if spec["buffers"]:
        ident += f"-b{spec['buffers']}"
    return ident


def file_id(path: Path, base: Path) -> str:
    try:
        return str(path.resolve().relative_to(base.resolve()))
    except ValueError:
        return str(path)


def union_length(ranges: list[tuple[int, int]]) -> int:
    """How many integers the half-open ranges cover together."""
    total = 0
    end = None
    for lo, hi in sorted(ranges):
        if end is None or lo > end:
            total += hi - lo
            end = hi
        elif hi > end:
            total += hi - end
            end = hi
    return total
