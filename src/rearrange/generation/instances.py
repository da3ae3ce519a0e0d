"""Random instances following the paper's experiments (arrangements, then candidate buffers).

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
from pydantic import ValidationError

from rearrange.generation.buffers import sample_buffers
from rearrange.generation.errors import MAX_BUFFERS, MAX_OBJECTS, GenerationError
from rearrange.generation.neighbours import CentreGrid, SizedPlacements
from rearrange.instance import MAX_MAGNITUDE_OVER_RADIUS, Instance

#: Bumped whenever the sampling changes, so a seed's output is tied to a version.
GENERATOR_VERSION = 1

#: Candidate draws per disc before giving up (random sequential addition jams near 0.547).
TRIES_PER_DISC = 20_000

_BATCH = 256


#: the factors of the mean radius a spread may give (beyond them the squares overflow and the
#: small discs fall below every tolerance)
SPREAD_LIMITS = (1e-6, 1e6)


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
    placed = SizedPlacements()
    for rank, i in enumerate(np.argsort(-radii, kind="stable")):
        r = float(radii[i])
        lo, hi = np.array([r, r]), np.array([width - r, height - r])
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
            ok = np.flatnonzero(placed.clear(cand, r))
            if len(ok):
                out[i] = cand[ok[0]]
                placed.add(out[i], r)
                break
    return out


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
    grid = CentreGrid(lo, hi, radius, n)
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
            first = grid.first_free(cand)
            if first is not None:
                grid.add(cand[first])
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
    _check_precision(
        r,
        f"a disc of radius {r:.6g} (from density {density:g} and {n_objects} objects)",
        width,
        height,
    )
    rng = np.random.default_rng(seed)
    lo, hi = np.array([r, r]), np.array([width - r, height - r])
    starts = _sample_arrangement(n_objects, lo, hi, r, rng, "start", density)
    goals = _sample_arrangement(n_objects, lo, hi, r, rng, "goal", density)
    metadata = _metadata(seed, density, n_objects, n_buffers)
    fields = {
        "workspace": {"width": float(width), "height": float(height)},
        "radius": r,
        "starts": starts.tolist(),
        "goals": goals.tolist(),
        "metadata": metadata,
    }
    return _with_buffers(fields, n_buffers, rng)


def _metadata(seed: int, density: float, n_objects: int, n_buffers: int) -> dict[str, object]:
    """The recipe recorded in a generated instance's ``metadata``."""
    return {
        "generator": "rearrange.generation",
        "generator_version": GENERATOR_VERSION,
        "seed": seed,
        "density": density,
        "n_objects": n_objects,
        "n_buffers": n_buffers,
    }


def _check_precision(radius: float, disc: str, width: float, height: float) -> None:
    """GenerationError unless an instance file can hold ``radius`` in this workspace."""
    if max(width, height) > MAX_MAGNITUDE_OVER_RADIUS * radius:
        raise GenerationError(
            f"{disc} is below 1/{MAX_MAGNITUDE_OVER_RADIUS:g} of the {width:g} x {height:g} "
            "workspace: doubles cannot hold such an instance precisely enough; raise the "
            "density or use fewer objects"
        )


def _with_buffers(fields: dict, n_buffers: int, rng: np.random.Generator) -> Instance:
    """The instance of ``fields``, with ``n_buffers`` candidate buffers sampled for it."""
    try:
        inst = Instance.model_validate(fields)
        if n_buffers:
            buffers = sample_buffers(inst, n_buffers, rng)
            inst = Instance.model_validate({**fields, "buffers": buffers.tolist()})
    except ValidationError as err:  # a limit of the file format the checks above missed
        message = err.errors()[0]["msg"].removeprefix("Value error, ")
        raise GenerationError(f"the generated instance is invalid: {message}") from None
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
    small = float(radii.min())
    _check_precision(small, f"the smallest disc, of radius {small:.6g}", width, height)
    starts = _sample_sized_arrangement(radii, width, height, rng, "start", density)
    goals = _sample_sized_arrangement(radii, width, height, rng, "goal", density)
    metadata = _metadata(seed, density, n_objects, n_buffers)
    metadata["radii_spread"] = [spread[0], spread[1]]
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
    if n_objects > MAX_OBJECTS:
        raise GenerationError(f"at most {MAX_OBJECTS} objects can be generated, got {n_objects}")
    if not is_num(density) or not 0 < density < 1:
        raise GenerationError(f"the density must be a number in (0, 1), got {density!r}")
    for name, v in (("width", width), ("height", height)):
        if not is_num(v) or not math.isfinite(v) or v <= 0:
            raise GenerationError(f"the {name} must be a finite number > 0, got {v!r}")
    if not is_int(n_buffers) or n_buffers < 0:
        raise GenerationError(f"the number of buffers must be an integer >= 0, got {n_buffers!r}")
    if n_buffers > MAX_BUFFERS:
        raise GenerationError(f"at most {MAX_BUFFERS} buffers can be sampled, got {n_buffers}")
    if not is_int(seed) or seed < 0:
        raise GenerationError(f"the seed must be an integer >= 0, got {seed!r}")
