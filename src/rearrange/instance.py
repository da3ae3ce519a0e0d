"""Rearrangement instances: the ``rearrangement-instance/1`` format, its validation and geometry.

An instance is a workspace (a rectangle or a polygon with holes), a disc radius, and the start
and goal centres of every disc, plus optional candidate buffer centres.  Loading validates
everything and raises :class:`InstanceError` with a message that names the offending field,
disc or pair, so that a user never sees a traceback for a bad file.
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from shapely.geometry import Polygon, box

INSTANCE_FORMAT = "rearrangement-instance/1"

#: Tolerance of validation and the plan checker, relative to the radius: discs may overlap
#: (or poke out of the workspace) by at most this fraction of the radius.
RELATIVE_TOLERANCE = 1e-7
#: ... but never less than this many units in the last place of the largest coordinate
#: magnitude, since doubles cannot place points (or measure distances) more finely there.
ULP_TOLERANCE = 8

# Limits: what doubles hold with room to spare (squares of coordinates neither overflow nor
# underflow, and the tolerance stays a small fraction of the radius).
#: Largest magnitude of any coordinate, side or radius.
MAX_MAGNITUDE = 1e100
#: Smallest radius.
MIN_RADIUS = 1e-100
#: Largest ratio of a coordinate's magnitude to the radius (the tolerance is then at most
#: about 2e-5 radii).
MAX_MAGNITUDE_OVER_RADIUS = 1e10
#: Deepest nesting of lists and objects in an instance or plan file.
MAX_JSON_DEPTH = 64
#: Longest integer literal (digits) in a file; longer ones cannot become a double.
MAX_INTEGER_DIGITS = 300

Point = tuple[float, float]


class InstanceError(ValueError):
    """A rearrangement instance (or the file holding it) is invalid; the message says why."""


def _finite_point(value: Any, where: str) -> Point:
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise ValueError(f"{where} must be a pair [x, y], got {value!r}")
    out = []
    for axis, v in zip("xy", value, strict=True):
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ValueError(f"{where} {axis} must be a number, got {v!r}")
        out.append(_bounded(v, f"{where} {axis}"))
    return (out[0], out[1])


def _bounded(value: int | float, where: str) -> float:
    """``value`` as a float if it is finite and at most ``MAX_MAGNITUDE`` in magnitude."""
    try:
        v = float(value)
    except OverflowError:  # an integer too large for a double
        raise ValueError(f"{where} is an integer too large for a double") from None
    if not math.isfinite(v):
        raise ValueError(f"{where} is {v}, which is not a finite number")
    if abs(v) > MAX_MAGNITUDE:
        raise ValueError(
            f"{where} is {v:.6g}: magnitudes above {MAX_MAGNITUDE:g} are not supported"
        )
    return v


def distinct_digits(found: float, needed: float) -> tuple[str, str]:
    """``found`` and ``needed`` printed with the fewest digits (at least 6) that tell them apart.

    An overlap of 1e-9 radii must not read "2 apart, at least 2 is needed".
    """
    for digits in range(6, 18):
        a, b = f"{found:.{digits}g}", f"{needed:.{digits}g}"
        if a != b:
            return a, b
    return f"{found!r}", f"{needed!r}"


def _reject_non_finite(value: Any, where: str) -> None:
    """Raise if a JSON-like value holds NaN or infinity (which JSON cannot carry)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{where} is {value}, which is not a finite number")
    if isinstance(value, dict):
        for k, v in value.items():
            _reject_non_finite(v, f"{where}.{k}")
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _reject_non_finite(v, f"{where}[{i}]")


def _positive_number(value: Any, where: str) -> float:
    """``value`` as a float if it is a finite, strictly positive JSON number (not a bool/str)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where} must be a number, got {value!r}")
    v = _bounded(value, where)
    if v <= 0:
        raise ValueError(f"{where} must be greater than 0, got {value!r}")
    return v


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


class Instance(BaseModel):
    """A uniform-disc rearrangement problem (format ``rearrangement-instance/1``).

    Object ``i`` starts at ``starts[i]`` and must end at ``goals[i]``; every disc has radius
    ``radius``.  ``buffers`` are optional candidate parking centres.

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

    format: Literal["rearrangement-instance/1"] = INSTANCE_FORMAT
    workspace: RectangleWorkspace | PolygonWorkspace = Field(
        description="The rectangle [0, width] x [0, height], or a polygon with holes"
    )
    radius: float = Field(gt=0, allow_inf_nan=False, description="Radius of every disc")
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
        if self.magnitude > MAX_MAGNITUDE_OVER_RADIUS * self.radius:
            raise ValueError(
                f"the workspace reaches {self.magnitude:.6g} from the origin, more than "
                f"{MAX_MAGNITUDE_OVER_RADIUS:g} x the radius ({self.radius:.6g}): doubles cannot "
                "hold such coordinates precisely enough; translate or scale the instance"
            )
        tol = self.tolerance
        for name in ("starts", "goals", "buffers"):
            pts = np.asarray(getattr(self, name), dtype=float).reshape(-1, 2)
            problem = self.placement_problem(pts)
            if problem is not None:
                i, what = problem
                x, y = pts[i]
                raise ValueError(f"{name}[{i}] at ({x:g}, {y:g}) {what}")
            if name == "buffers":  # candidate buffers may overlap anything: they are options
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

    def placement_problem(self, points: np.ndarray) -> tuple[int, str] | None:
        """The first disc centre in ``points`` whose disc leaves the workspace, and why.

        A disc fits when its centre lies in the workspace polygon (not in a hole) and is at
        least ``radius - tolerance`` from every boundary ring; touching the boundary is fine.
        Returns ``(index, description)`` naming the ring and the overshoot, or ``None``.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) == 0:
            return None
        ws = self.workspace_polygon
        r, tol = self.radius, self.tolerance
        rings = [ws.exterior, *ws.interiors]
        names = ["the workspace boundary"] + [f"hole {h}" for h in range(len(ws.interiors))]
        geoms = shapely.points(pts)
        dist = shapely.distance(np.asarray(rings, dtype=object)[:, None], geoms[None, :])
        inside = shapely.contains_xy(ws, pts[:, 0], pts[:, 1])
        on_edge = dist.min(axis=0) == 0.0
        bad = np.flatnonzero(~(inside | on_edge) | (dist.min(axis=0) < r - tol))
        if len(bad) == 0:
            return None
        i = int(bad[0])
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
        """
        return max(RELATIVE_TOLERANCE * self.radius, ULP_TOLERANCE * math.ulp(self.magnitude))

    @cached_property
    def free_space(self) -> Polygon:
        """Where a disc centre may be: the workspace eroded by the radius, conservatively.

        A rectangle erodes exactly.  A polygon is eroded by a radius slightly larger than
        ``radius`` so that the polygonal approximation of the rounded corners around holes
        and reflex vertices lies inside the true eroded set: sound, never too generous.
        """
        r = self.radius
        if isinstance(self.workspace, RectangleWorkspace):
            w, h = self.workspace.width, self.workspace.height
            if w < 2 * r or h < 2 * r:
                return Polygon()
            return box(r, r, w - r, h - r)
        quad = 32
        grown = r / math.cos(math.pi / (4 * quad))
        eroded = self.workspace_polygon.buffer(-grown, quad_segs=quad, join_style="round")
        return eroded  # type: ignore[return-value]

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


def format_validation_error(err: ValidationError, expected_format: str = INSTANCE_FORMAT) -> str:
    """The first error of a pydantic ``ValidationError`` as one line naming the field."""
    first = err.errors()[0]
    parts = [str(p) for p in first["loc"] if not str(p).startswith("function-")]
    loc = ""
    for p in parts:  # lists index as field[3], objects as field.sub
        loc += f"[{p}]" if p.isdigit() else (f".{p}" if loc else p)
    msg = str(first["msg"]).removeprefix("Value error, ")
    if first["type"] == "missing":
        return f"missing field '{loc}'"
    if first["type"] == "extra_forbidden":
        return f"unknown field '{loc}'"
    if first["type"] == "literal_error" and loc.rsplit(".", 1)[-1] == "format":
        return f"unknown format {first.get('input')!r}: expected {expected_format!r}"
    if not loc:
        return msg
    last = loc.rsplit(".", 1)[-1]
    if msg.startswith(loc):
        return msg
    if msg.startswith(last):  # the validator already named the field: keep the full path
        return loc[: len(loc) - len(last)] + msg
    return f"{loc}: {msg}"


def decode_json(text: str, source: str) -> Any:
    """Decode JSON text, rejecting ``NaN``/``Infinity``; errors name ``source``.

    Also refused, with one line rather than a ``RecursionError`` or a slow conversion: lists
    and objects nested more than ``MAX_JSON_DEPTH`` levels, and integer literals longer than
    ``MAX_INTEGER_DIGITS`` digits.
    """
    depth = nesting_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise InstanceError(
            f"{source}: lists and objects are nested {depth} levels deep; "
            f"at most {MAX_JSON_DEPTH} are supported"
        )
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_int=_parse_int)
    except json.JSONDecodeError as err:
        raise InstanceError(f"{source} is not valid JSON: {err}") from None
    except RecursionError:  # pragma: no cover - nesting_depth refuses these first
        raise InstanceError(f"{source}: lists and objects are nested too deeply") from None
    except ValueError as err:
        raise InstanceError(f"{source}: {err}") from None


_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"')


def nesting_depth(text: str, chunk: int = 1 << 22) -> int:
    """How deep the lists and objects of JSON ``text`` nest, without parsing it.

    Brackets inside strings do not count.  Runs in chunks with numpy, so a file of millions
    of points costs a fraction of its parse time and little memory.
    """
    skeleton = np.frombuffer(_JSON_STRING.sub("", text).encode("utf-8", "replace"), dtype=np.uint8)
    deepest = level = 0
    for lo in range(0, len(skeleton), chunk):
        c = skeleton[lo : lo + chunk]
        step = (
            (c == ord("[")).astype(np.int32) + (c == ord("{")) - (c == ord("]")) - (c == ord("}"))
        )
        run = np.cumsum(step) + level
        deepest = max(deepest, int(run.max()))
        level = int(run[-1])
    return deepest


def _parse_int(literal: str) -> int:
    if len(literal.lstrip("-")) > MAX_INTEGER_DIGITS:
        raise ValueError(
            f"an integer has {len(literal.lstrip('-'))} digits; "
            f"at most {MAX_INTEGER_DIGITS} are supported"
        )
    return int(literal)


def read_text(path: str | Path) -> str:
    """A file's text; an unreadable file raises :class:`InstanceError` naming it."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InstanceError(f"cannot read {p}: it is not UTF-8 text") from None
    except OSError as err:
        raise InstanceError(f"cannot read {p}: {err.strerror or err}") from None


class OutputError(InstanceError):
    """A file cannot be written where asked; the message says why (one line)."""


def check_writable(path: str | Path, inputs: Sequence[str | Path] = ()) -> Path:
    """``path`` if a file can be written there, else :class:`OutputError` saying why.

    Checked before long work (a solve, a render) so that the work is not lost: the folder
    must exist and take a new file (tried by creating and removing one), ``path`` must not be
    a folder, and it must not be one of the ``inputs`` (which writing would destroy).
    """
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"cannot write {p}: it is a directory")
    parent = p.parent
    if not parent.exists():
        raise OutputError(f"cannot write {p}: directory {parent} does not exist")
    if not parent.is_dir():
        raise OutputError(f"cannot write {p}: {parent} is not a directory")
    for source in inputs:
        if _same_file(p, Path(source)):
            raise OutputError(f"cannot write {p}: it is the input file; choose another name")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"cannot write {p}: permission denied")
    try:
        fd, probe = tempfile.mkstemp(dir=parent, prefix=f".{p.name}.", suffix=".probe")
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    os.close(fd)
    os.unlink(probe)
    return p


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder.

    A failure (a full disk, say) leaves the old file as it was and no temporary file behind;
    raises :class:`OutputError` naming the file.
    """
    p = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".part")
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fp:
            fp.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except OSError as err:
        raise OutputError(f"cannot write {p}: {err.strerror or err}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def parse_instance(data: Any) -> Instance:
    """Validate a decoded JSON value as an instance; raise :class:`InstanceError` if bad.

    Unlike constructing :class:`Instance` in Python, a file must state its ``format``.
    """
    if not isinstance(data, dict):
        raise InstanceError(f"an instance must be a JSON object, got {type(data).__name__}")
    if "format" not in data:
        raise InstanceError(f"missing field 'format' (expected {INSTANCE_FORMAT!r})")
    try:
        return Instance.model_validate(data)
    except ValidationError as err:
        raise InstanceError(format_validation_error(err)) from None


def load_instance(path: str | Path) -> Instance:
    """Read and validate an instance file; raise :class:`InstanceError` naming the problem."""
    data = decode_json(read_text(path), str(path))
    try:
        return parse_instance(data)
    except InstanceError as err:
        raise InstanceError(f"{path}: {err}") from None


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number (NaN and infinity are not allowed)")
