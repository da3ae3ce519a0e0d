"""The instance model: the ``rearrangement-instance/1`` and ``/2`` formats, validation, geometry.

An instance is a workspace (a rectangle or a polygon with holes), a disc radius (``/1``) or one
radius per disc (``/2``, see :mod:`rearrange.instance.radii`), and the start and goal centres
of every disc, plus optional candidate buffer centres.  Loading validates
everything and raises :class:`InstanceError` with a message that names the offending field,
disc or pair, so that a user never sees a traceback for a bad file.
"""

from __future__ import annotations

import json
import math
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    field_validator,
    model_serializer,
    model_validator,
)
from pydantic.json_schema import SkipJsonSchema
from shapely.geometry import Polygon, box

from rearrange.erosion import erode_polygon
from rearrange.instance import radii as _radii
from rearrange.instance.files import write_text_atomic
from rearrange.instance.values import (
    MAX_MAGNITUDE_OVER_RADIUS,
    MIN_RADIUS,
    RELATIVE_TOLERANCE,
    ULP_TOLERANCE,
    Point,
    _finite_point,
    _positive_number,
    _reject_non_finite,
    distinct_digits,
)
from rearrange.instance.workspace import PolygonWorkspace, RectangleWorkspace

INSTANCE_FORMAT = "rearrangement-instance/1"
#: The format with one radius per disc (``radii``); written only when the discs differ.
INSTANCE_FORMAT_RADII = "rearrangement-instance/2"
INSTANCE_FORMATS = (INSTANCE_FORMAT, INSTANCE_FORMAT_RADII)


class Instance(BaseModel):
    """A disc rearrangement problem (format ``rearrangement-instance/1`` or ``/2``).

    Object ``i`` starts at ``starts[i]`` and must end at ``goals[i]``; every disc has radius
    ``radius`` (``/1``), or disc ``i`` has radius ``radii[i]`` (``/2``).  ``buffers`` are
    optional candidate parking centres.  After validation ``radii`` holds one radius per disc
    for both formats, and ``radius`` the common radius (``None`` when the discs differ); an
    instance whose radii are all equal is the ``/1`` instance, and is written as ``/1``.

    Examples
    --------
    >>> inst = Instance.model_validate({
    ...     "format": "rearrangement-instance/1",
    ...     "workspace": {"width": 10, "height": 10}, "radius": 1,
    ...     "starts": [[2, 2]], "goals": [[8, 8]]})
    >>> inst.n
    1
    """

    model_config = ConfigDict(extra="forbid", frozen=True, ignored_types=(cached_property,))

    format: Literal["rearrangement-instance/1", "rearrangement-instance/2"] = INSTANCE_FORMAT
    workspace: RectangleWorkspace | PolygonWorkspace = Field(
        description="The rectangle [0, width] x [0, height], or a polygon with holes"
    )
    # validated by the "before" validators below; their JSON Schema is written by rearrange.schema
    radius: float | SkipJsonSchema[None] = Field(
        default=None, description="Radius of every disc (give radius or radii, not both)"
    )
    radii: tuple[float, ...] | SkipJsonSchema[None] = Field(
        default=None,
        description="Radius of disc i at index i, in the order of starts "
        "(format rearrangement-instance/2 only; instead of radius)",
    )
    starts: list[Point] = Field(description="Start centre [x, y] of object i at index i")
    goals: list[Point] = Field(description="Goal centre [x, y] of object i at index i")
    buffers: list[Point] = Field(
        default_factory=list, description="Optional candidate buffer (parking) centres"
    )
    metadata: dict[str, Any] = Field(
        default_factory=dict, description="Free-form data, e.g. the generator's seed"
    )

    @field_validator("workspace", mode="before")
    @classmethod
    def _pick_workspace(cls, v: Any) -> Any:
        if isinstance(v, dict):
            if "polygon" in v:
                return PolygonWorkspace.model_validate(v)
            if "width" in v or "height" in v:
                return RectangleWorkspace.model_validate(v)
            raise ValueError('workspace needs either "width" and "height" or "polygon"')
        if isinstance(v, RectangleWorkspace | PolygonWorkspace):
            return v
        raise ValueError(
            'workspace must be an object {"width", "height"} or {"polygon", "holes"}, '
            f"got {v!r}"
        )

    @field_validator("radius", mode="before")
    @classmethod
    def _check_radius(cls, v: Any) -> Any:
        r = _positive_number(v, "radius")
        if r < MIN_RADIUS:
            raise ValueError(f"radius is {r:.6g}: radii below {MIN_RADIUS:g} are not supported")
        return r

    @field_validator("radii", mode="before")
    @classmethod
    def _check_radii(cls, v: Any) -> Any:
        return _radii.positive_radii(v)

    @field_validator("starts", "goals", "buffers", mode="before")
    @classmethod
    def _check_points(cls, v: Any, info: Any) -> Any:
        if not isinstance(v, list):
            raise ValueError(f"{info.field_name} must be a list of [x, y] pairs")
        return [_finite_point(p, f"{info.field_name}[{i}]") for i, p in enumerate(v)]

    @field_validator("metadata", mode="after")
    @classmethod
    def _check_metadata(cls, v: dict[str, Any]) -> dict[str, Any]:
        _reject_non_finite(v, "metadata")
        return v

    @model_validator(mode="after")
    def _check_geometry(self) -> Instance:
        if len(self.starts) != len(self.goals):
            raise ValueError(
                f"starts has {len(self.starts)} discs but goals has {len(self.goals)}; "
                "object i starts at starts[i] and ends at goals[i]"
            )
        if not self.starts:
            raise ValueError("starts is empty: an instance needs at least one object")
        self._resolve_radii()
        smallest = min(self.radii)  # type: ignore[arg-type]
        if self.magnitude > MAX_MAGNITUDE_OVER_RADIUS * smallest:
            what = "the radius" if self.radius is not None else "the smallest radius"
            raise ValueError(
                f"the workspace reaches {self.magnitude:.6g} from the origin, more than "
                f"{MAX_MAGNITUDE_OVER_RADIUS:g} x {what} ({smallest:.6g}): doubles cannot "
                "hold such coordinates precisely enough; translate or scale the instance"
            )
        tol = self.tolerance
        for name in ("starts", "goals", "buffers"):
            pts = np.asarray(getattr(self, name), dtype=float).reshape(-1, 2)
            problem = self.placement_problem(pts, None if name == "buffers" else self.radii)
            if problem is not None:
                i, what = problem
                x, y = pts[i]
                raise ValueError(f"{name}[{i}] at ({x:g}, {y:g}) {what}")
            if name == "buffers":  # candidate buffers may overlap anything: they are options
                continue
            if self.radius is None:
                self._check_overlaps(name, pts)
                continue
            if len(pts) > 1:
                i, j, dist = _closest_pair_below(pts, 2 * self.radius - tol)
                if i >= 0:
                    found, needed = distinct_digits(dist, 2 * self.radius)
                    raise ValueError(
                        f"{name}[{i}] and {name}[{j}] overlap: their centres are {found} "
                        f"apart, at least {needed} (2 x radius) is needed"
                    )
        return self

    def _resolve_radii(self) -> None:
        """Exactly one of ``radius`` and ``radii``; then ``radii`` per disc, ``radius`` if equal.

        Idempotent: pydantic runs this again when a validated instance is put in a plan.
        """
        given = self.model_fields_set
        radius, radii = _radii.resolve(
            self.radius,
            self.radii,
            len(self.starts),
            both_given={"radius", "radii"} <= given,
            one_radius_format=self.format == INSTANCE_FORMAT and "format" in given,
        )
        # the model is frozen: set the derived, normalized fields once, here
        object.__setattr__(self, "radii", radii)
        object.__setattr__(self, "radius", radius)
        fmt = INSTANCE_FORMAT if radius is not None else INSTANCE_FORMAT_RADII
        object.__setattr__(self, "format", fmt)

    def _check_overlaps(self, name: str, pts: np.ndarray) -> None:
        """Discs of different sizes: no two closer than the sum of their radii."""
        hit = _radii.first_overlap(self, pts, self.radii)  # type: ignore[arg-type]
        if hit is not None:
            raise ValueError(hit.message(name))

    @model_serializer(mode="wrap")
    def _write_one_radius_field(self, handler: Any) -> dict[str, Any]:
        """Write ``radius`` (format ``/1``) when the discs are equal, else ``radii`` (``/2``)."""
        data = handler(self)
        if isinstance(data, dict):
            data.pop("radii" if self.radius is not None else "radius", None)
        return data

    def placement_problem(
        self, points: np.ndarray, radii: np.ndarray | None = None
    ) -> tuple[int, str] | None:
        """The first disc centre in ``points`` whose disc leaves the workspace, and why.

        A disc fits when its centre lies in the workspace polygon (not in a hole) and is at
        least ``radius - tolerance`` from every boundary ring; touching the boundary is fine.
        ``radii`` gives each point's disc radius (default: the smallest disc's, which is where
        a candidate buffer must fit); each is judged with its own tolerance.
        Returns ``(index, description)`` naming the ring and the overshoot, or ``None``.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return None
        ws = self.workspace_polygon
        if radii is None:
            radii = min(self.radii)  # type: ignore[arg-type]
        r_of = np.broadcast_to(np.asarray(radii, dtype=float), (len(pts),))
        tol_of = _radii.tolerance_for(self, r_of)
        rings = [ws.exterior, *ws.interiors]
        names = ["the workspace boundary"] + [f"hole {h}" for h in range(len(ws.interiors))]
        geoms = shapely.points(pts)
        dist = shapely.distance(np.asarray(rings, dtype=object)[:, None], geoms[None, :])
        inside = shapely.contains_xy(ws, pts[:, 0], pts[:, 1])
        on_edge = dist.min(axis=0) == 0.0
        bad = np.flatnonzero(~(inside | on_edge) | (dist.min(axis=0) < r_of - tol_of))
        if len(bad) == 0:
            return None
        i = int(bad[0])
        r = float(r_of[i])
        ring = int(np.argmin(dist[:, i]))
        d = float(dist[ring, i])
        if inside[i] or on_edge[i]:
            where = "pokes out of the workspace" if ring == 0 else f"pokes into {names[ring]}"
            found, needed = distinct_digits(d, r)
            return i, (
                f"{where} by {r - d:.6g} (its centre is {found} from {names[ring]}, "
                f"the radius is {needed})"
            )
        for h, hole in enumerate(ws.interiors):
            if shapely.contains_xy(Polygon(hole), *pts[i]):
                d = float(dist[h + 1, i])
                return i, (
                    f"is inside hole {h} (an obstacle): its centre is {d:.6g} inside it, "
                    f"so the disc overlaps the obstacle by {d + r:.6g}"
                )
        d = float(dist[0, i])
        return i, (
            f"is outside the workspace: its centre is {d:.6g} outside it, "
            f"so the disc pokes out by {d + r:.6g}"
        )

    # ----------------------------------------------------------------- derived geometry
    @property
    def n(self) -> int:
        """Number of objects."""
        return len(self.starts)

    @cached_property
    def workspace_polygon(self) -> Polygon:
        """The workspace as a shapely polygon (exact)."""
        return self.workspace.shape()

    @cached_property
    def size(self) -> float:
        """The workspace's size: the larger side of its bounding box."""
        x0, y0, x1, y1 = self.workspace_polygon.bounds
        return max(x1 - x0, y1 - y0)

    @cached_property
    def magnitude(self) -> float:
        """The largest coordinate magnitude of the workspace (every disc lies inside it)."""
        return float(np.abs(self.workspace_polygon.bounds).max())

    @property
    def tolerance(self) -> float:
        """Absolute geometric tolerance of validation and checking.

        ``RELATIVE_TOLERANCE`` times the radius, but at least ``ULP_TOLERANCE`` units in the
        last place of the largest coordinate, the finest distance doubles resolve there.
        With discs of different sizes: the smallest disc's (each disc and pair has its own,
        :func:`rearrange.instance.radii.tolerance_for`).
        """
        r = self.radius if self.radius is not None else min(self.radii)  # type: ignore[arg-type]
        return max(RELATIVE_TOLERANCE * r, ULP_TOLERANCE * math.ulp(self.magnitude))

    @cached_property
    def free_space(self) -> Polygon:
        """Where a disc centre may be: the workspace eroded by the radius.

        With discs of different sizes: where the smallest disc's centre may be (see
        :meth:`free_space_for`).
        """
        return self.free_space_for(min(self.radii))  # type: ignore[arg-type]

    def free_space_for(self, r: float) -> Polygon:
        """Where the centre of a disc of radius ``r`` may be: the workspace eroded by ``r``.

        A rectangle erodes exactly.  A polygon's straight walls erode exactly and the rounded
        corners (around holes and reflex vertices) by containing tangent polygons, with an
        exact tangent at every pose touching a corner (:func:`rearrange.erosion.erode_polygon`):
        sound, and a disc touching a wall can leave it.
        """
        if isinstance(self.workspace, RectangleWorkspace):
            w, h = self.workspace.width, self.workspace.height
            if w < 2 * r or h < 2 * r:
                return Polygon()
            return box(r, r, w - r, h - r)
        return erode_polygon(self.workspace_polygon, r, self.poses())  # type: ignore[return-value]

    def poses(self) -> np.ndarray:
        """All pose centres as an array ``(2n + b, 2)``: starts, then goals, then buffers."""
        pts = list(self.starts) + list(self.goals) + list(self.buffers)
        return np.asarray(pts, dtype=float).reshape(-1, 2)

    def to_json_dict(self) -> dict[str, Any]:
        """The instance as the JSON-ready dictionary of the file format."""
        return self.model_dump(mode="json", exclude_none=True)

    def dumps(self) -> str:
        """The instance as JSON text (deterministic)."""
        return json.dumps(self.to_json_dict(), indent=2, allow_nan=False)

    def save(self, path: str | Path) -> None:
        """Write the instance file (atomically; :class:`OutputError` if it cannot)."""
        write_text_atomic(path, self.dumps() + "\n")

    def __hash__(self) -> int:  # frozen pydantic models with lists are not hashable by default
        return hash(self.dumps())


def _closest_pair_below(points: np.ndarray, threshold: float) -> tuple[int, int, float]:
    """The first pair (i < j) of points closer than ``threshold``, or ``(-1, -1, inf)``."""
    from scipy.spatial import cKDTree

    tree = cKDTree(points)
    pairs = tree.query_pairs(max(threshold, 0.0), output_type="ndarray")
    if len(pairs) == 0:
        return -1, -1, math.inf
    d = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    bad = np.flatnonzero(d < threshold)
    if len(bad) == 0:
        return -1, -1, math.inf
    order = np.lexsort((pairs[bad, 1], pairs[bad, 0]))
    k = bad[order[0]]
    return int(pairs[k, 0]), int(pairs[k, 1]), float(d[k])
