"""Shared test settings: the same examples in every run, serial or on pytest-xdist workers.

Every hypothesis property draws derandomized examples (seeded from the test itself) and keeps
no example database, so no worker writes a shared ``.hypothesis`` folder and two runs of a
commit draw the same examples. A test's own ``@settings`` still sets its example count.

Hypothesis also draws, now and then, literals it finds in the project's loaded modules (its
"local constants"), so the examples would depend on which ``pputils`` modules a worker has
imported when a property runs, that is on the order the tests ran in. Every module is
imported here, before any test, so each worker in any order draws the same examples.
"""
import importlib
import pkgutil

import matplotlib
from hypothesis import settings

import pputils

matplotlib.use("Agg")
for _mod in pkgutil.walk_packages(pputils.__path__, "pputils."):
    if _mod.name != "pputils.__main__":
        importlib.import_module(_mod.name)

settings.register_profile("pp-unicycle", derandomize=True, database=None, deadline=None)
settings.load_profile("pp-unicycle")
