"""ipywidgets front-ends: sliders that re-run a figure function.

:func:`explore` takes any function returning a matplotlib figure and a set of slider
specifications, and redraws when a slider is released. An infeasible combination shows
the ``ValueError`` (or simulation error) message in the widget instead of a traceback.
"""
from __future__ import annotations

from typing import Callable

import ipywidgets as W
import matplotlib.pyplot as plt
from IPython.display import display

from .simulation import SimulationError

__all__ = ["Slider", "explore"]


class Slider(tuple):
    """``Slider(min, max, step, value)``: one float slider specification."""

    def __new__(cls, lo: float, hi: float, step: float, value: float):
        if not lo <= value <= hi:
            raise ValueError(f"slider value {value} outside [{lo}, {hi}]")
        return super().__new__(cls, (lo, hi, step, value))


def _make(name: str, spec) -> W.Widget:
    if isinstance(spec, W.Widget):
        return spec
    if isinstance(spec, (list, tuple)) and all(isinstance(s, str) for s in spec):
        return W.Dropdown(options=list(spec), value=spec[0], description=name)
    lo, hi, step, value = spec
    return W.FloatSlider(value=value, min=lo, max=hi, step=step, description=name, continuous_update=False,
                         readout_format=".3g", style={"description_width": "initial"})


def explore(figure: Callable[..., "plt.Figure"], fixed: dict | None = None, static: dict | None = None,
            **controls) -> W.VBox:
    """Sliders for ``figure(**values, **fixed)``; redraw on release.

    On the static site (the book build sets ``PPUTILS_STATIC=1``) a kernel-free explorer
    is shown instead, with frames precomputed over ``static`` ({name: [values]}).

    Parameters
    ----------
    figure : callable
        Returns a matplotlib Figure (e.g. ``pputils.figures.fig_3_10``).
    fixed : dict, optional
        Keyword arguments passed unchanged.
    static : dict, optional
        Values of the main parameters for the kernel-free explorer of the static site.
    **controls
        ``name=(min, max, step, value)`` for a float slider, a list of strings for a
        dropdown, or a ready ipywidget.

    Returns
    -------
    ipywidgets.VBox
        The controls, an error line and the output area (also displayed).
    """
    fixed = dict(fixed or {})
    widgets = {name: _make(name, spec) for name, spec in controls.items()}
    out = W.Output()
    error = W.HTML(value="")

    def redraw(_=None):
        values = {name: w.value for name, w in widgets.items()}
        with out:
            out.clear_output(wait=True)
            try:
                fig = figure(**values, **fixed)
            except (ValueError, SimulationError) as exc:
                error.value = f"<span style='color:#b00020'>&#9888; {type(exc).__name__}: {exc}</span>"
                return
            error.value = ""
            display(fig)
            plt.close(fig)

    for w in widgets.values():
        w.observe(redraw, names="value")
    box = W.VBox([W.HBox(list(widgets.values()), layout=W.Layout(flex_flow="row wrap")), error, out])
    redraw()
    display(box)
    return box
