"""scripts/build.py reads the book's pages on two processes, slowest first (Sphinx's own order would not)."""
from __future__ import annotations

import importlib.util
import multiprocessing
import time
from pathlib import Path

from sphinx.util.parallel import ParallelTasks

ROOT = Path(__file__).resolve().parents[1]
#: how many tasks have started (shared with the forked task processes)
STARTED = multiprocessing.get_context("fork").Value("i", 0)


def _build_script():
    spec = importlib.util.spec_from_file_location("pp_build", ROOT / "scripts" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _task(chunk):
    with STARTED.get_lock():
        rank = STARTED.value
        STARTED.value += 1
    time.sleep(0.2)   # every task is added before the first ends, as with real pages
    return chunk[0], rank


def test_pages_start_slowest_first():
    """The tasks of ``one_page_per_task``, run by Sphinx's ``ParallelTasks`` on 2 processes as its
    parallel reader runs them, start in the order of ``SLOWEST``, each within one place of its own
    (two that start together may start in either order); the pages it does not list after."""
    build = _build_script()
    pages = [*reversed(build.SLOWEST), "book/index", "book/cite"]
    ranks: dict[str, int] = {}
    tasks = ParallelTasks(2)
    for chunk in build.one_page_per_task(pages, 2):
        tasks.add_task(_task, chunk, lambda chunk, result: ranks.__setitem__(*result))
    tasks.join()
    assert all(abs(ranks[page] - i) <= 1 for i, page in enumerate(build.SLOWEST)), ranks
    assert min(ranks[p] for p in pages if p not in build.SLOWEST) >= len(build.SLOWEST) - 1, ranks
