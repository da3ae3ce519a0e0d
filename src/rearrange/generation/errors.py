"""The generator's error and its size limits."""

from __future__ import annotations

from rearrange.instance import InstanceError

#: Most discs one generated instance may have (the planners handle hundreds; beyond this the
#: sampling and the instance file take minutes).
MAX_OBJECTS = 10_000
#: Most candidate buffers one call may sample (the planners use a dozen; the cost grows with
#: the square of the count).
MAX_BUFFERS = 1_000


class GenerationError(InstanceError):
    """An instance (or buffer set) could not be generated with the requested parameters."""
