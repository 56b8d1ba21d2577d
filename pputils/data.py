"""The book's precomputed data: files in ``book/data`` beside this package (an editable install).

Notebooks, tests and scripts find them here, never relative to the current folder (a notebook
copied to JupyterLab's checkpoints, or run from another folder, reads the same files).
"""
from __future__ import annotations

from pathlib import Path

#: ``book/data`` of the checkout pputils is installed from
FOLDER = Path(__file__).resolve().parents[1] / "book" / "data"


def path(name: str) -> Path:
    """The data file ``name`` (e.g. ``"montecarlo.json"``); FileNotFoundError naming the script that writes it."""
    file = FOLDER / name
    if not file.exists():
        raise FileNotFoundError(f"{file} not found: the book's data come with a checkout (pip install -e .); "
                                "scripts/ and `make claims-data` write them")
    return file
