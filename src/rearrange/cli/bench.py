"""`rearrange` sub-commands (bench); filled in by its owner."""

from rearrange.cli.app import app  # noqa: F401
