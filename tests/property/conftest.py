"""Hypothesis profiles for the property tests.

``ci`` (the default, so ``make test`` and CI): derandomized. Every run draws the same examples, so main's result
does not depend on a seed, and a failure seen once is seen again on the next run, on any machine. No example
database: a clean clone has none to replay, and the examples are fixed anyway.

``explore``: fresh random examples on each run, with failures kept in ``.hypothesis/`` and replayed first next
time. This is how new counter-examples are looked for (each test's ``max_examples`` is its own), e.g.::

    HYPOTHESIS_PROFILE=explore .venv/bin/python -m pytest tests/property

A counter-example found that way becomes an ``@example`` or a unit test, so that the ``ci`` profile keeps it.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
# Loaded before the test modules are imported, so their ``@settings(...)`` inherit it.
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
