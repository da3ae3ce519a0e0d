"""Workspaces: the rectangle ``[0, width] x [0, height]`` or a polygon with holes."""

from __future__ import annotations

from typing import Any

import shapely
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from shapely.geometry import Polygon, box

from rearrange.instance.values import Point, _finite_point, _positive_number


class RectangleWorkspace(BaseModel):
    """The axis-aligned rectangle ``[0, width] x [0, height]``."""

    model_config = ConfigDict(extra="forbid")
    width: float = Field(gt=0, allow_inf_nan=False)
    height: float = Field(gt=0, allow_inf_nan=False)

    @field_validator("width", "height", mode="before")
    @classmethod
    def _check_side(cls, v: Any, info: Any) -> Any:
        return _positive_number(v, f"workspace.{info.field_name}")

    def shape(self) -> Polygon:
        return box(0.0, 0.0, self.width, self.height)


class PolygonWorkspace(BaseModel):
    """A simple polygon (counter-clockwise or not) with optional holes (fixed obstacles)."""

    model_config = ConfigDict(extra="forbid")
    polygon: list[Point]
    holes: list[list[Point]] = Field(default_factory=list)

    @field_validator("polygon", mode="before")
    @classmethod
    def _check_outline(cls, v: Any) -> Any:
        if not isinstance(v, list) or len(v) < 3:
            raise ValueError("workspace.polygon needs at least 3 vertices [x, y]")
        return [_finite_point(p, f"workspace.polygon[{i}]") for i, p in enumerate(v)]

    @field_validator("holes", mode="before")
    @classmethod
    def _check_holes(cls, v: Any) -> Any:
        if not isinstance(v, list):
            raise ValueError("workspace.holes must be a list of polygons")
        out = []
        for h, ring in enumerate(v):
            if not isinstance(ring, list) or len(ring) < 3:
                raise ValueError(f"workspace.holes[{h}] needs at least 3 vertices [x, y]")
            out.append([_finite_point(p, f"workspace.holes[{h}][{i}]") for i, p in enumerate(ring)])
        return out

    @model_validator(mode="after")
    def _check_valid(self) -> PolygonWorkspace:
        poly = self.shape()
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            raise ValueError(f"workspace polygon is invalid: {reason}")
        if poly.area <= 0:
            raise ValueError("workspace polygon has zero area")
        return self

    def shape(self) -> Polygon:
        return Polygon(self.polygon, self.holes)
