"""``jupyter-book build`` with the notebooks executed two at a time, the slowest first.

Usage (what ``make book`` and ``make test`` run; the arguments are those of ``jupyter-book build``)::

    python scripts/build.py . --all -W -n --keep-going

The book build executes every notebook (``execute_notebooks: force``) while Sphinx reads it,
and reads one page after the other: the second core of a 2-core machine idles through every
cell that is not an explorer's frame rendering. jupyter-book 1's command line has no
``--jobs`` option, though its ``build_sphinx`` accepts one, and Sphinx's parallel reader
groups the pages in alphabetical chunks (chapters 2 to 6 in one chunk). This script passes
``jobs`` and gives the reader one page per task, the slowest pages (:data:`SLOWEST`) first, so
two kernels run at once. The book's extensions declare themselves parallel-safe, except
jupyter-book's ``sphinx_multitoc_numbering``, which numbers the sections once every page is read
(in the main process: :data:`UNDECLARED_SAFE`); the cross-notebook glue is resolved after
all pages are read too. ``PP_BUILD_JOBS=1`` builds serially. With two kernels at once, each draws its
explorers' frames itself (``PPUTILS_EXPLORER_JOBS=1`` unless set).
"""
from __future__ import annotations

import os
import sys

import jupyter_book.sphinx
import sphinx.builders
from jupyter_book.cli.main import main
from sphinx.application import Sphinx

#: extensions that do not declare whether they are parallel-safe, and are when reading
UNDECLARED_SAFE = ("sphinx_multitoc_numbering",)

#: pages in decreasing execution time (measured in a book build on 2 cores); the others follow
SLOWEST = ["book/ch4_time_varying", "book/ch3_polar", "book/ch2_preliminaries", "book/ch5_ros",
           "book/appendix_claims", "book/appendix_verification", "book/beyond_limits",
           "book/appendix_montecarlo", "book/own_law", "book/beyond_ros_tv", "book/ch6_conclusions"]


def one_page_per_task(docnames, nproc, maxbatch=10) -> list[list[str]]:
    """Sphinx's ``make_chunks`` replaced: one page per task, started slowest first.

    Sphinx's ``ParallelTasks`` starts the first ``nproc`` tasks as they are added and keeps the
    others in a dict that it empties with ``popitem()``, last in first out: those go in reversed.
    (In slowest-first order, chapters 2 and 5 were read last, one core idle beside them.)
    """
    rank = {name: i for i, name in enumerate(SLOWEST)}
    pages = sorted(docnames, key=lambda name: rank.get(name, len(SLOWEST)))
    return [[name] for name in pages[:nproc] + pages[nproc:][::-1]]


def declare_safe(is_parallel_allowed):
    def allowed(self, typ: str) -> bool:
        for name in UNDECLARED_SAFE:
            ext = self.extensions.get(name)
            if typ == "read" and ext is not None and ext.parallel_read_safe is None:
                ext.parallel_read_safe = True
        return is_parallel_allowed(self, typ)
    return allowed


def with_jobs(build_sphinx, jobs: int):
    def build(*args, **kwargs):
        return build_sphinx(*args, **{**kwargs, "jobs": jobs})
    return build


if __name__ == "__main__":
    jobs = int(os.environ.get("PP_BUILD_JOBS") or min(2, os.cpu_count() or 1))
    if jobs > 1:
        # the kernels render explorer frames in their own process: with two notebooks at once both cores
        # are busy, and forking frame workers only adds work (ch3 and ch4 side by side: 304-319 CPU-s and
        # 161-169 s with one process per kernel, 344-352 CPU-s and 180-183 s with two)
        os.environ.setdefault("PPUTILS_EXPLORER_JOBS", "1")
        sphinx.builders.make_chunks = one_page_per_task
        Sphinx.is_parallel_allowed = declare_safe(Sphinx.is_parallel_allowed)
        jupyter_book.sphinx.build_sphinx = with_jobs(jupyter_book.sphinx.build_sphinx, jobs)
    main(["build", *sys.argv[1:]])
