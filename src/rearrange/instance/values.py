"""Numbers an instance may hold: the limits of doubles, the error type, the value checks.

Every coordinate, side and radius is a finite JSON number of magnitude at most
``MAX_MAGNITUDE``; the radius is at least ``MIN_RADIUS``; and no coordinate lies farther than
``MAX_MAGNITUDE_OVER_RADIUS`` radii from the origin, so that squares of distances neither
overflow nor underflow and the tolerance (see :attr:`rearrange.instance.Instance.tolerance`)
stays a small fraction of the radius.
"""

from __future__ import annotations

import math
from typing import Any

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
