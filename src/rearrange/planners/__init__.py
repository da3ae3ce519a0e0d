"""Planners behind one interface (see :mod:`rearrange.planners.base`).

Importing this package registers every planner module listed below.
"""

from rearrange.planners.base import (
    Capabilities,
    Move,
    Planner,
    PlannerResult,
    Status,
    get_planner,
    planner_names,
    register,
)
from rearrange.search.options import option, options

__all__ = [
    "Capabilities",
    "Move",
    "Planner",
    "PlannerResult",
    "Status",
    "get_planner",
    "option",
    "options",
    "planner_names",
    "register",
]

# Planner modules register themselves on import; add new ones here.
from rearrange.planners import (
    brute_force,  # noqa: F401
    clearing,  # noqa: F401
    dfs_dp,  # noqa: F401
    edfs_dp,  # noqa: F401
    fmrs,  # noqa: F401
    informed,  # noqa: F401
    ip,  # noqa: F401
    mrs,  # noqa: F401
    rrt,  # noqa: F401
)
