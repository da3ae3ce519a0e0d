"""Planners behind one interface (see :mod:`rearrange.planners.base`).

Importing this package registers every planner module listed below; :func:`get_planner` and
:func:`planner_names` live here (not in ``base``) so that a plugin importing the interface never
imports the other plugins.
"""

from rearrange.planners.base import (
    Capabilities,
    MixedRadiiError,
    Move,
    Planner,
    PlannerResult,
    Status,
    register,
    require_supported,
)
from rearrange.search.options import option, options

__all__ = [
    "Capabilities",
    "MixedRadiiError",
    "Move",
    "Planner",
    "PlannerResult",
    "Status",
    "get_planner",
    "option",
    "options",
    "planner_names",
    "register",
    "require_supported",
]

# Planner modules register themselves on import; add new ones here.
from rearrange.planners import (
    brute_force,  # noqa: F401
    clearing,  # noqa: F401
    dense,  # noqa: F401
    dfs_dp,  # noqa: F401
    edfs_dp,  # noqa: F401
    fmrs,  # noqa: F401
    informed,  # noqa: F401
    ip,  # noqa: F401
    mrs,  # noqa: F401
    rrt,  # noqa: F401
)
from rearrange.planners.base import _REGISTRY


def planner_names() -> list[str]:
    """Registered planner names, in registration order."""
    return list(_REGISTRY)


def get_planner(name: str) -> type[Planner]:
    """The planner class registered as ``name``; ``KeyError`` with the known names if absent."""
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(_REGISTRY)
        raise KeyError(f"unknown planner {name!r} (known: {known})") from None
