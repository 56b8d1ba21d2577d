"""Re-execute notebooks in place so that their saved outputs (which nbval checks) are current.

Usage: python scripts/execute_notebooks.py [book/ch3_polar.ipynb ...]   (default: every notebook in book/)
Run it after a change to pputils that changes a printed number; commit the notebooks it rewrites.
Saved widget state and execution timestamps are dropped.
"""
from __future__ import annotations

import glob
import sys
import time

import nbformat
from nbclient import NotebookClient


def execute(path: str) -> float:
    nb = nbformat.read(path, as_version=4)
    start = time.perf_counter()
    NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": "book"}}).execute()
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:  # execution timestamps only make diffs noisy
        cell.metadata.pop("execution", None)
    nbformat.write(nb, path)
    return time.perf_counter() - start


if __name__ == "__main__":
    paths = sys.argv[1:] or sorted(glob.glob("book/*.ipynb"))
    for p in paths:
        print(f"{p}: {execute(p):.0f} s", flush=True)
