"""Every figure of the book, one function each, keyed by the thesis' figure number.

``fig_3_10()`` returns the matplotlib Figure that the book shows as Figure 3.10; its
keyword arguments are the settings a reader may change (gains, bounds, initial pose).
:func:`write_all` writes every registered figure as PNG (``python -m pputils figures``).

This package is the book-production side of pputils (it needs matplotlib; ``import pputils``
does not load it). Figures of chapters 2-3 live in :mod:`pputils.figures.polar`, chapter 4 in
:mod:`pputils.figures.time_varying`, chapter 5 in :mod:`pputils.figures.ros`; each registers its
functions with :func:`register`. The plotting helpers are :mod:`pputils.figures.plotting`, the
drawn diagrams :mod:`pputils.figures.diagrams`, the chapter 6 comparison
:mod:`pputils.figures.compare` and the Fig. 4.15 gain search :mod:`pputils.figures.tuning`.
For the old flat path, ``pputils.figures.fig_3_10`` still resolves to the chapter 2-3 function.
"""
from __future__ import annotations

import importlib
import os
import re
from typing import Any, Callable, Mapping

import matplotlib.pyplot as plt

from .. import checks

__all__ = ["FIGURES", "EXTRAS", "register", "get", "write_all"]

#: figure number (e.g. "3.10") -> function returning a matplotlib Figure
FIGURES: dict[str, Callable[..., "plt.Figure"]] = {}
#: figures of the book that the thesis does not have (e.g. "3.8c", a corrected law beside Fig. 3.8);
#: unnumbered on the site, written by :func:`write_all` too
EXTRAS: dict[str, Callable[..., "plt.Figure"]] = {}

_MODULES = ("pputils.figures.polar", "pputils.figures.time_varying", "pputils.figures.ros")


def register(number: str, *, extra: bool = False) -> Callable:
    """Decorator: register a figure function under its thesis number.

    ``extra=True`` registers a figure that the thesis does not have (key such as ``"3.8c"``)
    in :data:`EXTRAS` instead of :data:`FIGURES`.
    """
    def deco(fn: Callable) -> Callable:
        (EXTRAS if extra else FIGURES)[number] = fn
        fn.figure_number = number
        return fn
    return deco


def check_law_key(value: Any) -> str:
    """A law key is a string: ``4.20`` (a float) would silently become ``"4.2"``."""
    if not isinstance(value, str):
        raise ValueError(f"a law key must be a string such as '4.20', got {value!r} ({type(value).__name__})")
    return value


def check_options(values: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments a figure passes to ``simulate``: numbers as floats, ``goal`` a pose,
    ``reference`` and ``method`` a string or None (``simulate`` checks their values)."""
    out: dict[str, Any] = {}
    for name, value in values.items():
        if value is None or name in ("reference", "method"):
            if isinstance(value, (list, dict, set)):
                raise ValueError(f"{name} = {value!r} must be a string or None")
            out[name] = value
        else:
            out[name] = checks.pose(value, name) if name == "goal" else checks.real(value, name)
    return out


def _load_all() -> None:
    for name in _MODULES:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise


def _key(number: str) -> tuple:
    """Sort key: "3.10" after "3.9"; an extra such as "3.8c" right after "3.8"."""
    parts = []
    for p in number.split("."):
        m = re.fullmatch(r"(\d+)(\D*)", p)
        parts.append((int(m.group(1)), m.group(2)) if m else (10**9, p))
    return tuple(parts)


def get(number: str) -> Callable[..., "plt.Figure"]:
    """The function of figure ``number`` (or of an extra); ``ValueError`` for an unknown number."""
    _load_all()
    try:
        return FIGURES[number] if number in FIGURES else EXTRAS[number]
    except KeyError:
        known = ", ".join(sorted({**FIGURES, **EXTRAS}, key=_key))
        raise ValueError(f"unknown figure {number!r}; known: {known}") from None


def write_all(out: str, only: list[str] | None = None, dpi: int = 120) -> list[str]:
    """Write figures (all, or the numbers in ``only``) to ``out/fig_N_M.png``; returns the paths.

    Without ``only`` every thesis figure and every extra is written. Unknown numbers in
    ``only`` raise ``ValueError`` before anything is written.
    """
    _load_all()
    numbers = sorted({**FIGURES, **EXTRAS}, key=_key) if not only else list(only)
    functions = [get(n) for n in numbers]
    os.makedirs(out, exist_ok=True)
    written = []
    for number, fn in zip(numbers, functions):
        fig = fn()
        path = os.path.join(out, f"fig_{number.replace('.', '_')}.png")
        fig.savefig(path, dpi=dpi, bbox_inches="tight", metadata={"Software": None})
        plt.close(fig)
        written.append(path)
    return written


_SUBMODULES = ("polar", "time_varying", "ros", "plotting", "diagrams", "compare", "tuning")


def __getattr__(name: str):
    """Old flat path: ``pputils.figures.fig_3_10``, ``pputils.figures.run`` ... (chapters 2-3)."""
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name.startswith("__"):
        raise AttributeError(name)
    polar = importlib.import_module(f"{__name__}.polar")
    try:
        return getattr(polar, name)
    except AttributeError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
