"""Planner options: one way to declare them, validated when the planner is built.

A planner's options are a frozen, strict pydantic dataclass declared with :func:`options`;
each field is an :func:`option` with its default, its one-line meaning and its range or
choices (``Literal``), so a bad value is refused at construction with one line naming the
parameter, never deep inside a run::

    @options
    class Options:
        dive_after: int = option(1000, "local searches before the dive shares the time", ge=0)
        dive: Literal["tree", "routes", "off"] = option("tree", "how the dive searches")

Strict means no coercion: ``true`` is not ``1``, ``"3"`` is not ``3`` (an integer is a valid
float); floats must be finite.  Engines may take these objects as their settings, which is why
the mechanism lives below the planner layer.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar

from pydantic import ConfigDict, Field, ValidationError
from pydantic.dataclasses import dataclass as pydantic_dataclass

__all__ = ["OptionError", "build_options", "meanings", "option", "options"]

_CONFIG = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False)

T = TypeVar("T")


class OptionError(ValueError):
    """A parameter that does not exist, or a value of the wrong type or out of its range."""


def option(default: Any, meaning: str, **constraints: Any) -> Any:
    """A field: its default, its one-line meaning and pydantic constraints (``ge``, ``le``...)."""
    if not meaning or "\n" in meaning:
        raise ValueError("an option's meaning is one non-empty line")
    return Field(default, description=meaning, **constraints)


def options(cls: type[T]) -> type[T]:
    """Class decorator: ``cls`` as a frozen, strict, validated dataclass of documented options.

    Every field must be declared with :func:`option` (a default and a meaning).
    """
    built = pydantic_dataclass(frozen=True, config=_CONFIG)(cls)
    for name, info in built.__pydantic_fields__.items():
        if not info.description:
            raise TypeError(f"{cls.__qualname__}.{name} needs option(default, meaning)")
    return built


def is_validated(cls: type) -> bool:
    """Whether ``cls`` was declared with :func:`options` (else a plain dataclass)."""
    return hasattr(cls, "__pydantic_fields__")


def meanings(cls: type) -> dict[str, str]:
    """Each option's one-line meaning (empty for a plain dataclass's fields)."""
    fields = getattr(cls, "__pydantic_fields__", {})
    return {
        f.name: (fields[f.name].description or "") if f.name in fields else ""
        for f in dataclasses.fields(cls)
    }


def build_options(cls: type[T], owner: str, params: Mapping[str, Any]) -> T:
    """``cls(**params)``, with every refusal as an :class:`OptionError` of one line.

    ``owner`` names the options in messages (``informed.dive_after: ...``).
    """
    known = [f.name for f in dataclasses.fields(cls)]  # type: ignore[arg-type]
    for key in params:
        if key not in known:
            names = ", ".join(sorted(known)) or "none"
            raise OptionError(f"planner {owner!r} has no parameter {key!r} (parameters: {names})")
    try:
        return cls(**params)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(part) for part in first["loc"]) or "?"
        got = first.get("input")
        raise OptionError(f"{owner}.{where} {_explain(first)}, got {got!r}") from None


def _explain(error: Any) -> str:
    """A pydantic error as ``must be ...`` (its own words for the kinds not listed)."""
    ctx = error.get("ctx", {})
    kind = error["type"]
    words = {
        "bool_type": "must be true or false",
        "int_type": "must be an integer",
        "int_from_float": "must be an integer",
        "float_type": "must be a number",
        "finite_number": "must be a finite number",
        "string_type": "must be a string",
        "literal_error": f"must be one of {ctx.get('expected', '')}",
    }
    if kind in words:
        return words[kind]
    for bound, sign in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
        if bound in ctx:
            return f"must be {sign} {ctx[bound]}"
    return "is refused: " + error["msg"][:1].lower() + error["msg"][1:]
