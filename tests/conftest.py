"""Shared test settings: the same examples in every run, serial or on pytest-xdist workers.

Every hypothesis property draws derandomized examples (seeded from the test itself) and keeps
no example database, so no worker writes a shared ``.hypothesis`` folder and two runs of a
commit draw the same examples. A test's own ``@settings`` still sets its example count.
"""
from hypothesis import settings

settings.register_profile("pp-unicycle", derandomize=True, database=None, deadline=None)
settings.load_profile("pp-unicycle")
