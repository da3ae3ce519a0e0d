"""Search engines: the algorithms behind the planner plugins of :mod:`rearrange.planners`.

Each module is one algorithm or one shared utility (buffers, minimum-constraint walks,
shortening); engines never import planner plugins, and plugins never import each other.
"""
