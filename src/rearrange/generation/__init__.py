"""Random instances following the paper's experiments, and candidate buffer sampling.

:mod:`~rearrange.generation.instances` draws the arrangements (the paper's protocol),
:mod:`~rearrange.generation.buffers` the candidate buffers, both through the exact neighbour
indexes of :mod:`~rearrange.generation.neighbours`.  The same arguments and seed give the same
instance, byte for byte.
"""

from rearrange.generation.buffers import BUFFER_TRIES, sample_buffers
from rearrange.generation.errors import MAX_BUFFERS, MAX_OBJECTS, GenerationError
from rearrange.generation.instances import (
    GENERATOR_VERSION,
    SPREAD_LIMITS,
    TRIES_PER_DISC,
    check_radii_spread,
    generate_instance,
    radii_for_density,
    radius_for_density,
)

__all__ = [
    "BUFFER_TRIES",
    "GENERATOR_VERSION",
    "MAX_BUFFERS",
    "MAX_OBJECTS",
    "SPREAD_LIMITS",
    "TRIES_PER_DISC",
    "GenerationError",
    "check_radii_spread",
    "generate_instance",
    "radii_for_density",
    "radius_for_density",
    "sample_buffers",
]
