"""Search engines: the algorithms behind the planner plugins."""
