"""Random instances following the paper's experiments, and candidate buffer sampling.

Density is ``D = n * pi * r^2 / area``: the area the ``n`` discs of one arrangement cover,
over the workspace's area, so the radius follows as ``r = sqrt(D * area / (pi * n))``.
Starts are sampled uniformly in the free space (the workspace eroded by ``r``), each
rejected while it overlaps an earlier start; goals likewise, independently of the starts.
Candidate buffers are sampled to overlap the fewest start, goal and earlier buffer discs (as
in the authors' code: 500 tries allowing 0 overlaps, then 500 allowing 1, and so on).

Discs of different sizes (``radii_spread=(lo, hi)``): each disc draws a factor uniformly in
``[lo, hi]``, the factors are scaled so that ``sum(pi r_i^2) / area = D``, and the discs are
placed largest first (ties in index order), each in the workspace eroded by its own radius and
rejected while closer than ``r_i + r_j`` to a placed disc.  Without a spread (or with
``lo == hi``) the output is the uniform generator's, byte for byte.

Every sampling loop is bounded, so an unreachable density raises :class:`GenerationError`
instead of hanging.  All randomness comes from one seeded ``numpy.random.Generator``: the
same arguments give the same instance, byte for byte.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from rearrange.instance import Instance, InstanceError

#: Bumped whenever the sampling changes, so a seed's output is tied to a version.
GENERATOR_VERSION = 1

#: Candidate draws per disc before giving up (random sequential addition jams near 0.547).
TRIES_PER_DISC = 20_000

#: Candidate draws per allowed-overlap level when sampling buffers (the authors' value).
BUFFER_TRIES = 500

_BATCH = 256

#: Beyond this many cells (tiny discs in a large workspace) candidates are tested directly;
#: below this many discs the direct test is faster (benchmarks/bench_io.py).
_MAX_GRID_CELLS = 4_000_000
_MIN_GRID_DISCS = 200


#: the factors of the mean radius a spread may give (beyond them the squares overflow and the
#: small discs fall below every tolerance)
SPREAD_LIMITS = (1e-6, 1e6)


class GenerationError(InstanceError):
    """An instance (or buffer set) could not be generated with the requested parameters."""


def radius_for_density(n_objects: int, density: float, area: float) -> float:
    """The disc radius at which ``n_objects`` discs cover ``density`` of ``area``."""
    return math.sqrt(density * area / (math.pi * n_objects))


def radii_for_density(
    n_objects: int,
    density: float,
    area: float,
    spread: tuple[float, float],
    rng: np.random.Generator,
) -> np.ndarray:
    """Radii drawn uniformly in ``spread`` times the mean, scaled to cover ``density`` of ``area``.

    The factors fix the ratios only: ``r_i = f_i * sqrt(D * area / (pi * sum f_j^2))`` so that
    ``sum(pi r_i^2) / area`` is exactly the density asked for.
    """
    f = rng.uniform(spread[0], spread[1], size=n_objects)
    return f * math.sqrt(density * area / (math.pi * float(np.sum(f * f))))


def _sample_sized_arrangement(
    radii: np.ndarray,
    width: float,
    height: float,
    rng: np.random.Generator,
    what: str,
    density: float,
) -> np.ndarray:
    """Centres for discs of ``radii``, largest first, pairwise at least ``r_i + r_j`` apart.

    Disc ``i`` draws candidates uniformly in ``[r_i, width - r_i] x [r_i, height - r_i]`` and
    takes the first one clear of every placed disc (batches as in the uniform sampler).
    """
    n = len(radii)
    out = np.empty((n, 2))
    placed: list[int] = []
    for rank, i in enumerate(np.argsort(-radii, kind="stable")):
        r = float(radii[i])
        lo, hi = np.array([r, r]), np.array([width - r, height - r])
        need2 = (r + radii[placed]) ** 2  # (placed,)
        tries = 0
        while True:
            if tries >= TRIES_PER_DISC:
                raise GenerationError(
                    f"could not place {what} disc {rank + 1} of {n} (object {i}, radius "
                    f"{r:.6g}) after {TRIES_PER_DISC} random tries: density {density:g} is too "
                    "high for random placement (it jams near 0.5); use a lower density"
                )
            batch = 8 if tries == 0 else _BATCH
            cand = rng.uniform(lo, hi, size=(batch, 2))
            tries += batch
            d2 = ((cand[:, None, :] - out[placed][None, :, :]) ** 2).sum(axis=2)
            ok = np.flatnonzero((d2 >= need2[None, :]).all(axis=1))
            if len(ok):
                out[i] = cand[ok[0]]
                placed.append(int(i))
                break
    return out


class _Grid:
    """Accepted centres in square cells of side ``sqrt(2) * r``: at most one centre per cell.

    Two centres in one cell would be closer than the cell's diagonal ``2r``, so a cell holds
    one index; a candidate only needs the 5 x 5 cells around its own.  The answers are those
    of a brute-force test against every centre (the speed-up changes no output).
    """

    _OFFSETS = np.array([(dx, dy) for dx in range(-2, 3) for dy in range(-2, 3)])

    def __init__(self, lo: np.ndarray, hi: np.ndarray, radius: float, capacity: int) -> None:
        self.lo = lo
        self.cell = math.sqrt(2.0) * radius
        shape = np.floor((hi - lo) / self.cell).astype(int) + 1
        self.index: np.ndarray | None = None  # None: compare with every centre
        if capacity >= _MIN_GRID_DISCS and float(np.prod(shape + 4.0)) <= _MAX_GRID_CELLS:
            self.index = np.full(tuple(shape + 4), -1, dtype=np.int64)  # 2 cells of padding
        self.points = np.empty((capacity, 2))
        self.count = 0
        self.min_d2 = (2.0 * radius) ** 2

    def _cells(self, pts: np.ndarray) -> np.ndarray:
        return np.floor((pts - self.lo) / self.cell).astype(int) + 2

    def free(self, cand: np.ndarray) -> np.ndarray:
        """Which candidates keep ``2r`` from every accepted centre."""
        if self.index is None:
            d2 = ((cand[:, None, :] - self.points[None, : self.count, :]) ** 2).sum(axis=2)
            return (d2 >= self.min_d2).all(axis=1)
        near = self._cells(cand)[:, None, :] + self._OFFSETS[None, :, :]  # (B, 25, 2)
        idx = self.index[near[..., 0], near[..., 1]]  # (B, 25)
        pts = self.points[np.maximum(idx, 0)]
        d2 = ((pts - cand[:, None, :]) ** 2).sum(axis=2)
        return ((idx < 0) | (d2 >= self.min_d2)).all(axis=1)

    def add(self, p: np.ndarray) -> None:
        if self.index is not None:
            cx, cy = self._cells(p[None, :])[0]
            self.index[cx, cy] = self.count
        self.points[self.count] = p
        self.count += 1


def _sample_arrangement(
    n: int,
    lo: np.ndarray,
    hi: np.ndarray,
    radius: float,
    rng: np.random.Generator,
    what: str,
    density: float,
) -> np.ndarray:
    """``n`` centres uniform in the box ``[lo, hi]``, pairwise at least ``2 * radius`` apart.

    Sequential rejection: each disc takes the first candidate that keeps ``2r`` from every
    earlier one (candidates are drawn in batches, consumed in order).
    """
    grid = _Grid(lo, hi, radius, n)
    for k in range(n):
        tries = 0
        while True:
            if tries >= TRIES_PER_DISC:
                raise GenerationError(
                    f"could not place {what} disc {k + 1} of {n} after {TRIES_PER_DISC} random "
                    f"tries: density {density:g} is too high for random placement "
                    "(it jams near 0.5); use a lower density"
                )
            batch = 8 if tries == 0 else _BATCH  # small first draw: cheap at low density
            cand = rng.uniform(lo, hi, size=(batch, 2))
            tries += batch
            ok = np.flatnonzero(grid.free(cand))
            if len(ok):
                grid.add(cand[ok[0]])
                break
    return grid.points


def generate_instance(
    n_objects: int,
    density: float,
    width: float = 1000.0,
    height: float = 1000.0,
    n_buffers: int = 0,
    seed: int = 0,
    radii_spread: tuple[float, float] | None = None,
) -> Instance:
    """A random rectangle instance with ``n_objects`` discs at ``density`` (paper's protocol).

    Parameters
    ----------
    n_objects
        Number of discs (>= 1).
    density
        ``n * pi * r^2 / (width * height)``, in ``(0, 1)``; the radius follows from it.
    width, height
        The workspace rectangle ``[0, width] x [0, height]``.
    n_buffers
        Number of candidate buffers to sample with :func:`sample_buffers` (stored in the
        instance's ``buffers``).
    seed
        Seed of the ``numpy.random.Generator``; recorded in ``metadata`` with the density and
        the generator version.
    radii_spread
        ``(lo, hi)`` with ``0 < lo <= hi``: discs of different sizes, drawn uniformly in
        ``[lo, hi]`` times the mean and scaled to the density (see the module docstring);
        recorded in ``metadata``.  ``None`` or ``lo == hi``: every disc the same.

    Raises
    ------
    GenerationError
        For out-of-range parameters or when the discs do not fit after bounded tries.

    Examples
    --------
    >>> inst = generate_instance(10, 0.2, seed=3)
    >>> inst.n, round(inst.radius, 3)
    (10, 79.788)
    """
    _check_params(n_objects, density, width, height, n_buffers, seed)
    if radii_spread is not None:
        lo, hi = check_radii_spread(radii_spread)
        if lo != hi:
            return _generate_sized(n_objects, density, width, height, n_buffers, seed, (lo, hi))
    area = width * height
    r = radius_for_density(n_objects, density, area)
    if 2 * r > min(width, height):
        raise GenerationError(
            f"a disc of radius {r:.6g} (from density {density:g} and {n_objects} objects) "
            f"does not fit in a {width:g} x {height:g} workspace"
        )
    rng = np.random.default_rng(seed)
    lo, hi = np.array([r, r]), np.array([width - r, height - r])
    starts = _sample_arrangement(n_objects, lo, hi, r, rng, "start", density)
    goals = _sample_arrangement(n_objects, lo, hi, r, rng, "goal", density)
    metadata: dict[str, object] = {
        "generator": "rearrange.generation",
        "generator_version": GENERATOR_VERSION,
        "seed": seed,
        "density": density,
        "n_objects": n_objects,
        "n_buffers": n_buffers,
    }
    fields = {
        "workspace": {"width": float(width), "height": float(height)},
        "radius": r,
        "starts": starts.tolist(),
        "goals": goals.tolist(),
        "metadata": metadata,
    }
    return _with_buffers(fields, n_buffers, rng)


def _with_buffers(fields: dict, n_buffers: int, rng: np.random.Generator) -> Instance:
    """The instance of ``fields``, with ``n_buffers`` candidate buffers sampled for it."""
    inst = Instance.model_validate(fields)
    if n_buffers:
        buffers = sample_buffers(inst, n_buffers, rng)
        inst = Instance.model_validate({**fields, "buffers": buffers.tolist()})
    return inst


def check_radii_spread(spread: object) -> tuple[float, float]:
    """``(lo, hi)`` as floats if ``0 < lo <= hi`` are finite numbers, else GenerationError."""
    ok = (
        isinstance(spread, tuple | list)
        and len(spread) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in spread)
    )
    if not ok:
        raise GenerationError(f"the radii spread must be two numbers (min, max), got {spread!r}")
    lo, hi = float(spread[0]), float(spread[1])  # type: ignore[index]
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
        raise GenerationError(
            f"the radii spread needs 0 < min <= max (finite numbers), got {lo:g}:{hi:g}"
        )
    if lo < SPREAD_LIMITS[0] or hi > SPREAD_LIMITS[1]:
        raise GenerationError(
            f"the radii spread {lo:g}:{hi:g} is outside {SPREAD_LIMITS[0]:g}:"
            f"{SPREAD_LIMITS[1]:g} (factors of the mean radius)"
        )
    return lo, hi


def _generate_sized(
    n_objects: int,
    density: float,
    width: float,
    height: float,
    n_buffers: int,
    seed: int,
    spread: tuple[float, float],
) -> Instance:
    """:func:`generate_instance` for discs of different sizes (``spread`` with lo < hi)."""
    rng = np.random.default_rng(seed)
    radii = radii_for_density(n_objects, density, width * height, spread, rng)
    big = float(radii.max())
    if 2 * big > min(width, height):
        raise GenerationError(
            f"the largest disc, of radius {big:.6g} (from density {density:g}, {n_objects} "
            f"objects and spread {spread[0]:g}:{spread[1]:g}), does not fit in a "
            f"{width:g} x {height:g} workspace"
        )
    starts = _sample_sized_arrangement(radii, width, height, rng, "start", density)
    goals = _sample_sized_arrangement(radii, width, height, rng, "goal", density)
    metadata: dict[str, object] = {
        "generator": "rearrange.generation",
        "generator_version": GENERATOR_VERSION,
        "seed": seed,
        "density": density,
        "n_objects": n_objects,
        "n_buffers": n_buffers,
        "radii_spread": [spread[0], spread[1]],
    }
    fields = {
        "workspace": {"width": float(width), "height": float(height)},
        "radii": radii.tolist(),
        "starts": starts.tolist(),
        "goals": goals.tolist(),
        "metadata": metadata,
    }
    return _with_buffers(fields, n_buffers, rng)


def _check_params(
    n_objects: int, density: float, width: float, height: float, n_buffers: int, seed: int
) -> None:
    def is_int(v: object) -> bool:
        return isinstance(v, int | np.integer) and not isinstance(v, bool)

    def is_num(v: object) -> bool:
        return isinstance(v, int | float | np.number) and not isinstance(v, bool)

    if not is_int(n_objects) or n_objects < 1:
        raise GenerationError(f"the number of objects must be an integer >= 1, got {n_objects!r}")
    if not is_num(density) or not 0 < density < 1:
        raise GenerationError(f"the density must be a number in (0, 1), got {density!r}")
    for name, v in (("width", width), ("height", height)):
        if not is_num(v) or not math.isfinite(v) or v <= 0:
            raise GenerationError(f"the {name} must be a finite number > 0, got {v!r}")
    if not is_int(n_buffers) or n_buffers < 0:
        raise GenerationError(f"the number of buffers must be an integer >= 0, got {n_buffers!r}")
    if not is_int(seed) or seed < 0:
        raise GenerationError(f"the seed must be an integer >= 0, got {seed!r}")


def _uniform_in(
    region: shapely.Geometry, count: int, rng: np.random.Generator, max_batches: int = 1000
) -> np.ndarray:
    """``count`` points uniform in ``region`` (rejection from its bounding box)."""
    x0, y0, x1, y1 = region.bounds
    shapely.prepare(region)
    out: list[np.ndarray] = []
    have = 0
    batch = max(count, _BATCH)
    for _ in range(max_batches):
        cand = rng.uniform((x0, y0), (x1, y1), size=(batch, 2))
        keep = cand[shapely.contains_xy(region, cand[:, 0], cand[:, 1])]
        out.append(keep)
        have += len(keep)
        if have >= count:
            return np.concatenate(out)[:count]
    raise GenerationError("the free space is too thin to sample points in it")


def sample_buffers(
    instance: Instance,
    count: int,
    rng: np.random.Generator,
    extra_avoid: np.ndarray | None = None,
) -> np.ndarray:
    """``count`` candidate buffer centres overlapping the fewest start, goal and buffer discs.

    For each buffer, :data:`BUFFER_TRIES` uniform points of the free space are drawn while
    allowing 0 overlaps, then 1, and so on (an overlap: a centre closer than ``2r`` to a start,
    goal, instance buffer, earlier sampled buffer or a row of ``extra_avoid``); the first
    point within the allowance is taken.  This always ends: at ``len(avoid)`` overlaps any
    point qualifies.  With discs of different sizes a buffer is sized for the smallest disc:
    it lies where that disc fits, and overlaps a pose closer than ``r_min`` plus the radius of
    the disc standing there (starts and goals: their owner's; other buffers: ``r_min``).

    Returns
    -------
    numpy.ndarray
        Shape ``(count, 2)``.

    Raises
    ------
    GenerationError
        When the free space is empty (the discs do not fit) or ``count`` is negative.
    """
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 0:
        raise GenerationError(f"the number of buffers must be an integer >= 0, got {count!r}")
    free = instance.free_space
    if free.is_empty or free.area <= 0:
        raise GenerationError("the free space is empty: no buffer can be placed")
    avoid = [instance.poses()]
    if extra_avoid is not None:
        avoid.append(np.asarray(extra_avoid, dtype=float).reshape(-1, 2))
    pts = np.concatenate(avoid)
    if instance.radius is not None:
        min_d2: float | np.ndarray = (2.0 * instance.radius) ** 2
    else:
        small = min(instance.radii)
        owners = np.concatenate([instance.radii, instance.radii])
        owners = np.concatenate([owners, np.full(len(pts) - len(owners), small)])
        min_d2 = (small + owners) ** 2
    out = np.empty((count, 2))
    for b in range(count):
        allowed = 0
        while True:
            cand = _uniform_in(free, BUFFER_TRIES, rng)
            d2 = ((cand[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2)
            overlaps = (d2 < min_d2).sum(axis=1)  # min_d2: a number, or one per column
            ok = np.flatnonzero(overlaps <= allowed)
            if len(ok):
                out[b] = cand[ok[0]]
                break
            allowed += 1
        pts = np.vstack([pts, out[b]])
        if not isinstance(min_d2, float):
            min_d2 = np.append(min_d2, (2.0 * min(instance.radii)) ** 2)
    return out
