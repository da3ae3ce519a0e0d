"""Solve in a normalised frame: the workspace's corner at the origin, the disc radius about 1.

The region graph, the path finder and the planners work with tolerances relative to the
radius (``1e-9 R`` vertex snapping, ``1e-11`` of the instance size, ...).  Far from the
origin (a room at ``(1e10, -1e10)``) or very small or large (a radius of ``1e-12`` or a
workspace ``1e150`` wide) those tolerances fall below what doubles resolve at the
coordinates, or squares overflow, and answers go wrong.  :class:`Normalization` maps an
instance to ``x' = (x - corner) / s`` with ``s`` the power of two nearest the radius, an
*exact* map (:func:`exact_frame`: no coordinate moves by an ulp, so touching discs still
touch), the pipeline plans there and maps the polylines back with
:meth:`Normalization.moves_back`; the exact checker judges them in the original frame.
:class:`~rearrange.geometry.region_graph.RegionGraph` and
:func:`~rearrange.geometry.paths.find_path` apply the same map internally, so direct callers
get the same answers.

It refuses, with an :class:`~rearrange.instance.InstanceError` naming the limit, only what
doubles cannot hold:

* a workspace more than :data:`MAX_SPAN` radii across (normalised coordinates beyond that
  resolve less than the ``1e-9 R`` the construction snaps vertices at);
* coordinates so large next to the radius that doubles space them more than
  :data:`MAX_ULP` radii apart (positions themselves are then not known to the tolerance).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydantic import Field

from rearrange.instance import (
    INSTANCE_FORMAT,
    INSTANCE_FORMAT_RADII,
    Instance,
    InstanceError,
    PolygonWorkspace,
    RectangleWorkspace,
)
from rearrange.plan import PlanMove

#: The widest workspace, in radii, that the region graph resolves (``1e6 * 2^-52 < 1e-9``).
MAX_SPAN = 1e6
#: The coarsest spacing of doubles at the instance's coordinates, in radii.
MAX_ULP = 1e-6

Point = tuple[float, float]


class NormalizedInstance(Instance):
    """An instance in the normalised frame, keeping the original's tolerance (in radii).

    Its geometry was validated in the original frame; the normalised copy is built without
    re-validation, since rounding by the map may move a touching disc by an ulp.
    """

    tolerance_floor: float = Field(default=0.0, exclude=True)

    @property
    def tolerance(self) -> float:
        return max(super().tolerance, self.tolerance_floor)


def power_of_two_near(r: float) -> float:
    """The power of two nearest ``r`` (in log scale): dividing by it is exact."""
    return math.ldexp(1.0, round(math.log2(r)))


def exact_frame(coords: np.ndarray, corner: Sequence[float], r: float) -> tuple[Point, float]:
    """``(origin, scale)`` of an exact map ``x' = (x - origin) / scale`` of ``coords``.

    ``scale`` is the power of two nearest ``r`` (so the radius becomes 0.71 .. 1.41 and
    dividing rounds nothing); ``origin`` is ``corner`` on each axis where the coordinates lie
    farther from 0 than they spread (only there does translating gain precision) and
    subtracting it is exact for every coordinate (Sterbenz's lemma makes it so far from the
    origin), else 0 on that axis.  The map and its inverse then move no point by an ulp, so
    a disc touching a wall or a disc still touches it.
    """
    pts = np.asarray(coords, dtype=float).reshape(-1, 2)
    origin = []
    for axis in (0, 1):
        t = float(corner[axis])
        x = pts[:, axis]
        if not abs(t) > float(x.max() - x.min()):
            origin.append(0.0)
            continue
        d = x - t
        # Knuth's TwoSum of x + (-t): the rounding error of d, exactly
        bb = d - x
        err = (x - (d - bb)) + (-t - bb)
        origin.append(t if np.all(err == 0.0) and np.all(np.isfinite(d)) else 0.0)
    return (origin[0], origin[1]), power_of_two_near(r)


@dataclass(frozen=True)
class Normalization:
    """The map ``x' = (x - origin) / scale`` of one instance, and its normalised copy."""

    original: Instance
    instance: NormalizedInstance
    origin: Point
    scale: float

    @classmethod
    def of(cls, instance: Instance) -> Normalization:
        """Normalise ``instance``; raises :class:`InstanceError` if doubles cannot hold it.

        With discs of different sizes the smallest radius sets the scale and the limits (the
        tolerances of the smallest disc are the finest the geometry needs).
        """
        r = float(min(instance.radii))  # type: ignore[arg-type]
        x0, y0, x1, y1 = instance.workspace_polygon.bounds
        with np.errstate(over="ignore"):
            span = max(x1 - x0, y1 - y0) / r
        if not span <= MAX_SPAN:
            raise InstanceError(
                f"the workspace is {span:.3g} radii across; at most {MAX_SPAN:g} can be "
                "solved (doubles cannot resolve the geometry's 1e-9 r tolerances beyond that)"
            )
        pts = np.array(
            [[x0, y0], [x1, y1], *instance.starts, *instance.goals, *instance.buffers],
            dtype=float,
        )
        big = float(np.abs(pts).max())
        ulp = math.ulp(big)
        if ulp > MAX_ULP * r:
            raise InstanceError(
                f"coordinates up to {big:.3g} with a radius of {r:.3g}: doubles are "
                f"{ulp:.3g} = {ulp / r:.3g} radii apart there (at most {MAX_ULP:g} radii can be "
                "solved); move the instance nearer the origin"
            )
        if isinstance(instance.workspace, RectangleWorkspace):
            origin, scale = (0.0, 0.0), power_of_two_near(r)
        else:
            ws = instance.workspace
            coords = np.array([*ws.polygon, *(p for h in ws.holes for p in h)], dtype=float)
            origin, scale = exact_frame(np.vstack([coords, pts]), (x0, y0), r)
        norm = cls(instance, None, origin, scale)  # type: ignore[arg-type]
        object.__setattr__(norm, "instance", norm._normalized())
        return norm

    # ------------------------------------------------------------------ the maps
    def to_normalized(self, pts: Sequence[Sequence[float]] | np.ndarray) -> list[Point]:
        """Points of the original frame in the normalised one."""
        ox, oy = self.origin
        s = self.scale
        return [((float(x) - ox) / s, (float(y) - oy) / s) for x, y in pts]

    def to_original(self, pts: Sequence[Sequence[float]] | np.ndarray) -> list[Point]:
        """Points of the normalised frame in the original one."""
        ox, oy = self.origin
        s = self.scale
        return [(float(x) * s + ox, float(y) * s + oy) for x, y in pts]

    def moves_back(
        self, moves: Sequence[PlanMove], poses: np.ndarray | None = None
    ) -> list[PlanMove]:
        """Realised moves mapped to the original frame.

        Path ends that are poses of the normalised instance become the original pose
        exactly (not the pose mapped twice), so a disc ends precisely on its goal; ``poses``
        are further normalised poses (sampled buffers) the moves may end on, mapped back.
        """
        exact: dict[Point, Point] = {}
        inst, orig = self.instance, self.original
        for a, b in (
            (inst.starts, orig.starts),
            (inst.goals, orig.goals),
            (inst.buffers, orig.buffers),
        ):
            for p, q in zip(a, b, strict=True):
                exact.setdefault((float(p[0]), float(p[1])), (float(q[0]), float(q[1])))
        if poses is not None:
            extra = [(float(x), float(y)) for x, y in np.asarray(poses).reshape(-1, 2)]
            for p, q in zip(extra, self.to_original(extra), strict=True):
                exact.setdefault(p, q)
        out = []
        for m in moves:
            path = self.to_original(m.path)
            for i in (0, -1):
                key = (float(m.path[i][0]), float(m.path[i][1]))
                if key in exact:
                    path[i] = exact[key]
            out.append(PlanMove(object=m.object, path=path))
        return out

    # ------------------------------------------------------------------ construction
    def _normalized(self) -> NormalizedInstance:
        orig = self.original
        s = self.scale
        ws = orig.workspace
        if isinstance(ws, RectangleWorkspace):
            workspace: RectangleWorkspace | PolygonWorkspace = RectangleWorkspace.model_construct(
                width=ws.width / s, height=ws.height / s
            )
        else:
            workspace = PolygonWorkspace.model_construct(
                polygon=self.to_normalized(ws.polygon),
                holes=[self.to_normalized(h) for h in ws.holes],
            )
        return NormalizedInstance.model_construct(
            format=INSTANCE_FORMAT if orig.radius is not None else INSTANCE_FORMAT_RADII,
            workspace=workspace,
            radius=None if orig.radius is None else orig.radius / s,
            radii=tuple(r / s for r in orig.radii),
            starts=self.to_normalized(orig.starts),
            goals=self.to_normalized(orig.goals),
            buffers=self.to_normalized(orig.buffers),
            metadata=dict(orig.metadata),
            tolerance_floor=orig.tolerance / s,
        )
