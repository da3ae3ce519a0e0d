"""Test-suite settings shared by every test module.

Hypothesis explores new random examples on every run by default, which finds bugs but makes
a red CI run a matter of luck.  ``.ci/run`` sets ``HYPOTHESIS_PROFILE=ci``: the same examples
every run (``derandomize``), no example database; locally the default profile keeps
exploring.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
