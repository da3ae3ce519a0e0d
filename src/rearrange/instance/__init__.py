"""Rearrangement instances: the ``rearrangement-instance/1`` format, its validation and geometry.

An instance is a workspace (a rectangle or a polygon with holes), a disc radius, and the start
and goal centres of every disc, plus optional candidate buffer centres.  Loading validates
everything and raises :class:`InstanceError` with a message that names the offending field,
disc or pair, so that a user never sees a traceback for a bad file.

The package's modules, from the bottom up: :mod:`~rearrange.instance.values` (the limits of
what doubles hold, the error type, number checks), :mod:`~rearrange.instance.workspace`,
:mod:`~rearrange.instance.files` (reading JSON text safely, writing files without losing
data), :mod:`~rearrange.instance.model` (:class:`Instance`) and
:mod:`~rearrange.instance.loading` (validating files).
"""

from rearrange.instance.files import (
    OutputError,
    check_writable,
    decode_json,
    nesting_depth,
    read_text,
    write_text_atomic,
)
from rearrange.instance.loading import format_validation_error, load_instance, parse_instance
from rearrange.instance.model import (
    INSTANCE_FORMAT,
    INSTANCE_FORMAT_RADII,
    INSTANCE_FORMATS,
    Instance,
)
from rearrange.instance.radii import MixedRadiiError
from rearrange.instance.values import (
    MAX_INTEGER_DIGITS,
    MAX_JSON_DEPTH,
    MAX_MAGNITUDE,
    MAX_MAGNITUDE_OVER_RADIUS,
    MIN_RADIUS,
    RELATIVE_TOLERANCE,
    ULP_TOLERANCE,
    InstanceError,
    Point,
    _finite_point,
    distinct_digits,
)
from rearrange.instance.workspace import PolygonWorkspace, RectangleWorkspace

__all__ = [
    "INSTANCE_FORMAT",
    "INSTANCE_FORMATS",
    "INSTANCE_FORMAT_RADII",
    "MAX_INTEGER_DIGITS",
    "MAX_JSON_DEPTH",
    "MAX_MAGNITUDE",
    "MAX_MAGNITUDE_OVER_RADIUS",
    "MIN_RADIUS",
    "RELATIVE_TOLERANCE",
    "ULP_TOLERANCE",
    "Instance",
    "InstanceError",
    "MixedRadiiError",
    "OutputError",
    "Point",
    "PolygonWorkspace",
    "RectangleWorkspace",
    "_finite_point",
    "check_writable",
    "decode_json",
    "distinct_digits",
    "format_validation_error",
    "load_instance",
    "nesting_depth",
    "parse_instance",
    "read_text",
    "write_text_atomic",
]
