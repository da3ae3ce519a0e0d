"""Validating decoded JSON as an instance, and loading instance files (one-line errors)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import ValidationError

from rearrange.instance.files import decode_json, read_text
from rearrange.instance.model import INSTANCE_FORMAT, Instance
from rearrange.instance.values import InstanceError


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
