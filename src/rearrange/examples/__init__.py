"""Built-in example instances and plans, shipped inside the package.

``swap-and-shift``: a 12 x 8 rectangle where objects 0 and 1 swap places (one buffer move
needed) and object 2 moves up; it comes with a valid hand-made plan.
``l-with-post``: an L-shaped room with a square post (a hole in the workspace polygon).

Examples
--------
>>> from rearrange import examples
>>> examples.names()
['l-with-post', 'swap-and-shift']
>>> examples.load("swap-and-shift").n
3
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from rearrange.instance import Instance, InstanceError, load_instance

if TYPE_CHECKING:
    from rearrange.plan import Plan

Kind = Literal["instance", "plan"]


def names(kind: Kind = "instance") -> list[str]:
    """Names of the built-in examples of ``kind`` (sorted)."""
    suffix = f".{kind}.json"
    root = resources.files(__name__)
    return sorted(p.name.removesuffix(suffix) for p in root.iterdir() if p.name.endswith(suffix))


def path(name: str, kind: Kind = "instance") -> Path:
    """The file of built-in example ``name`` (an instance, or with ``kind="plan"`` its plan).

    Raises
    ------
    InstanceError
        When there is no such example; the message lists the available names.
    """
    p = resources.files(__name__) / f"{name}.{kind}.json"
    if not p.is_file():
        raise InstanceError(
            f"unknown example {kind} {name!r}: choose one of {', '.join(names(kind)) or 'none'}"
        )
    return Path(str(p))


def load(name: str) -> Instance:
    """The built-in example instance ``name``."""
    return load_instance(path(name))


def load_example_plan(name: str) -> Plan:
    """The built-in example plan ``name``."""
    from rearrange.plan import load_plan

    return load_plan(path(name, "plan"))
