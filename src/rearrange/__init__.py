"""rearrange: uniform object rearrangement planning for identical discs.

The package follows the pipeline of Wang, Gao, Nakhimovich, Yu and Bekris (ICRA 2021):
instances -> region graph -> monotone and non-monotone planners -> plans -> exact checker.
"""

from rearrange.instance import Instance, InstanceError, load_instance, parse_instance

__version__ = "0.1.0"

__all__ = ["Instance", "InstanceError", "__version__", "load_instance", "parse_instance"]
