"""Every figure of the book, one function each, keyed by the thesis' figure number.

``fig_3_10()`` returns the matplotlib Figure that the book shows as Figure 3.10; its
keyword arguments are the settings a reader may change (gains, bounds, initial pose).
:func:`write_all` writes every registered figure as PNG (``python -m pputils figures``).

Figures of chapters 2-3 live in this module, chapter 4 in :mod:`pputils.figures_tv`,
chapter 5 in :mod:`pputils.figures_ros`; each registers its functions with :func:`register`.
"""
from __future__ import annotations

import importlib
import os
from typing import Callable

import matplotlib.pyplot as plt

__all__ = ["FIGURES", "register", "get", "write_all"]

#: figure number (e.g. "3.10") -> function returning a matplotlib Figure
FIGURES: dict[str, Callable[..., "plt.Figure"]] = {}

_MODULES = ("pputils.figures", "pputils.figures_tv", "pputils.figures_ros")


def register(number: str) -> Callable:
    """Decorator: register a figure function under its thesis number."""
    def deco(fn: Callable) -> Callable:
        FIGURES[number] = fn
        fn.figure_number = number
        return fn
    return deco


def _load_all() -> None:
    for name in _MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise


def _key(number: str) -> tuple[int, ...]:
    return tuple(int(p) for p in number.split("."))


def get(number: str) -> Callable[..., "plt.Figure"]:
    """The function of figure ``number``; ``ValueError`` for an unknown number."""
    _load_all()
    try:
        return FIGURES[number]
    except KeyError:
        raise ValueError(f"unknown figure {number!r}; known: {', '.join(sorted(FIGURES, key=_key))}") from None


def write_all(out: str, only: list[str] | None = None, dpi: int = 120) -> list[str]:
    """Write figures (all, or the numbers in ``only``) to ``out/fig_N_M.png``; returns the paths."""
    _load_all()
    numbers = sorted(FIGURES, key=_key) if not only else [n for n in only]
    os.makedirs(out, exist_ok=True)
    written = []
    for number in numbers:
        fig = get(number)()
        path = os.path.join(out, f"fig_{number.replace('.', '_')}.png")
        fig.savefig(path, dpi=dpi, metadata={"Software": None})
        plt.close(fig)
        written.append(path)
    return written
