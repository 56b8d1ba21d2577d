"""ipywidgets front-ends: sliders that re-run a figure function.

:func:`explore` takes any function returning a matplotlib figure and a set of slider
specifications, and redraws when a slider is released. An infeasible combination shows
the ``ValueError`` (or simulation error) message in the widget instead of a traceback, and
hides the figure of the previous values; a run that crosses a bound is drawn up to the
crossing, marked. A figure that can be updated in place (``fig.pputils_update``, e.g. Fig
3.10) is kept: a slider move updates its curves and renders it again in its fixed layout,
without building a new figure; its axes keep their views while the new data fits them, and then
only the data is drawn on the frame of the last full draw (:func:`pputils.figures.plotting.draw_live`).
Any other figure is built anew and drawn in the layout of the previous one when it fits (no
layout pass).

On the static site there is no kernel to run the callbacks, so when
:func:`pputils.interactive.explorer.static_mode` is on (the book build) :func:`explore` shows a
kernel-free explorer with precomputed frames instead, and no widget at all.
"""
from __future__ import annotations

import dataclasses
import html
import inspect
import traceback
from typing import Any, Callable

import ipywidgets as W
import matplotlib.pyplot as plt
from IPython import get_ipython
from IPython.display import display

from . import explorer
from ..figures.plotting import detach, draw_live, freeze_layout, render_live, show_crossings, views
from ..simulation import SimulationError

__all__ = ["Slider", "explore", "ExploreBox"]

#: resolution of the live explorer's image (dots per inch): a 10 in figure is 800 px, wider than
#: the book's column (672 px), and a fifth fewer pixels to draw than at 90 dpi
LIVE_DPI = 80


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


# --------------------------------------------------------------------------- shown once per cell
# explore() displays its result itself, so that it shows wherever it is called in a cell;
# when it is also the cell's last expression, IPython would display the returned object a
# second time. The objects below skip that echo: they know the cell that displayed them.

_cells = [0]


def _count_cell(*_args) -> None:
    _cells[0] += 1


def _cell() -> int | None:
    """A number that changes with every cell run (None outside IPython)."""
    ip = get_ipython()
    if ip is None:
        return None
    if _count_cell not in ip.events.callbacks["pre_run_cell"]:
        ip.events.register("pre_run_cell", _count_cell)
    return _cells[0]


class _ShownOnce:
    _shown_in: int | None = None

    def _show(self) -> None:
        display(self._bundle(), raw=True)
        self._shown_in = _cell()

    def _ipython_display_(self) -> None:
        if self._shown_in is None or self._shown_in != _cell():
            display(self._bundle(), raw=True)

    def _bundle(self) -> dict:
        raise NotImplementedError


class ExploreBox(_ShownOnce, W.VBox):
    """The ipywidgets interface returned by :func:`explore` (a ``VBox``)."""

    def _bundle(self) -> dict:
        return W.VBox._repr_mimebundle_(self)


class StaticView(_ShownOnce):
    """What :func:`explore` returns in static mode: the explorer and its HTML."""

    def __init__(self, static: explorer.StaticExplorer):
        self.explorer = static
        self.html = static.html()

    def _bundle(self) -> dict:
        return {"text/html": self.html, "text/plain": f"<{self.explorer.title}: {len(self.explorer.frames)} frames>"}


# --------------------------------------------------------------------------- explore

def _message(exc: Exception) -> str:
    """The explorer's error line: the message of a value the figure refuses; for any other
    exception (a bug, not the values) also its traceback."""
    text = html.escape(f"{type(exc).__name__}: {exc}")
    out = f"<span style='color:#b00020'>&#9888; {text}</span>"
    if not isinstance(exc, (ValueError, SimulationError)):
        tb = html.escape("".join(traceback.format_exception(exc)))
        out += f"<details><summary>traceback (an error in the code, not in these values)</summary><pre>{tb}</pre></details>"
    return out


def _default(name: str, figure: Callable, controls: dict, widgets: dict | None) -> Any:
    if widgets is not None and name in widgets:
        return widgets[name].value
    spec = controls.get(name)
    if isinstance(spec, W.Widget):
        return spec.value
    if isinstance(spec, (list, tuple)) and spec and all(isinstance(s, str) for s in spec):
        return spec[0]
    if isinstance(spec, (list, tuple)) and len(spec) == 4:
        return spec[3]
    try:
        p = inspect.signature(figure).parameters.get(name)
    except (TypeError, ValueError):
        p = None
    return p.default if p is not None and p.default is not inspect.Parameter.empty else None


def _check_static(figure: Callable, static: dict) -> None:
    try:
        params = inspect.signature(figure).parameters
    except (TypeError, ValueError):
        return
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    unknown = [name for name in static if name not in params]
    if unknown:
        raise ValueError(f"static: {', '.join(unknown)} not parameters of {getattr(figure, '__name__', figure)}")


def _static_from(controls: dict, n: int = 5) -> dict:
    """Values for the static explorer when none are given: ``n`` per float slider, every option."""
    static = {}
    for name, spec in controls.items():
        if isinstance(spec, W.Widget):
            options = getattr(spec, "options", None)
            if options:
                static[name] = [o[1] if isinstance(o, tuple) else o for o in options]
            elif isinstance(spec, (W.FloatSlider, W.IntSlider)):
                spec = (spec.min, spec.max, spec.step, spec.value)
        if isinstance(spec, (list, tuple)) and spec and all(isinstance(s, str) for s in spec):
            static[name] = list(spec)
        elif isinstance(spec, (list, tuple)) and len(spec) == 4:
            lo, hi, step = (float(x) for x in spec[:3])
            static[name] = sorted({round(round((lo + (hi - lo) * i / (n - 1)) / step) * step, 12) for i in range(n)})
    return static


_used_ids: dict[str, int] = {}


def _static_view(figure: Callable, fixed: dict, static: dict, controls: dict) -> StaticView:
    defaults = {name: d for name in static if (d := _default(name, figure, controls, None)) is not None}
    ex = explorer.build(figure, static, defaults, fixed)
    seen = _used_ids.get(ex.uid, 0)          # the same explorer twice in one kernel: distinct ids
    _used_ids[ex.uid] = seen + 1
    if seen:
        ex = dataclasses.replace(ex, uid=f"{ex.uid}-{seen + 1}")
    return StaticView(ex)


def explore(figure: Callable[..., "plt.Figure"], fixed: dict | None = None, static: dict | None = None,
            **controls) -> "ExploreBox | StaticView":
    """Sliders for ``figure(**values, **fixed)``; redraw on release.

    On the static site (the book build sets ``PPUTILS_STATIC=1``) a kernel-free explorer
    is shown instead, with frames precomputed over ``static`` ({name: [values]}), and no
    ipywidget. Either way the interface is displayed once, also when the call is the
    cell's last expression.

    Parameters
    ----------
    figure : callable
        Returns a matplotlib Figure (e.g. ``pputils.figures.fig_3_10``).
    fixed : dict, optional
        Keyword arguments passed unchanged.
    static : dict, optional
        Values of the main parameters for the kernel-free explorer of the static site, in
        slider order. Each starts at the default of its control (or of ``figure``); see
        :func:`pputils.interactive.explorer.build`. Without it, five values of each slider's range.
    **controls
        ``name=(min, max, step, value)`` for a float slider, a list of strings for a
        dropdown, or a ready ipywidget.

    Returns
    -------
    ExploreBox or StaticView
        Live: the ``VBox`` of controls, error line and output area. Static: the explorer.

    Raises
    ------
    ValueError
        A name in ``static`` that ``figure`` does not take.
    """
    fixed = dict(fixed or {})
    if static:
        _check_static(figure, static)
    if explorer.static_mode():
        view = _static_view(figure, fixed, static or _static_from(controls), controls)
        view._show()
        return view

    widgets = {name: _make(name, spec) for name, spec in controls.items()}
    image = W.Image(format="png", layout=W.Layout(max_width="100%", height="auto"))
    error = W.HTML(value="")
    state: dict = {"fig": None, "layout": None}

    def redraw(_=None):
        values = {name: w.value for name, w in widgets.items()}
        fig = state["fig"]
        try:
            if fig is not None:
                before = views(fig)
                with show_crossings():
                    fig.pputils_update(**values, **fixed)     # same figure, new data: no new layout
                draw_live(fig, before)                        # only the data, when no view changed
            elif state["layout"] is not None:   # a new figure, in the last one's layout when it fits
                fig, state["layout"] = explorer.draw(figure, values, fixed, LIVE_DPI, state["layout"])
            else:
                with show_crossings():
                    fig = detach(figure(**values, **fixed))
                if hasattr(fig, "pputils_update"):
                    freeze_layout(fig, LIVE_DPI)             # kept, and updated in place
                    state["fig"] = fig
                else:
                    state["layout"] = explorer.lay_out(fig, LIVE_DPI)
            png = render_live(fig)
        except Exception as exc:                           # every error is shown here, none swallowed
            state["fig"] = None                            # may be half updated: rebuilt next time
            image.layout.display = "none"                  # no stale figure beside the message
            error.value = _message(exc)
            return
        error.value = ""
        image.value = png
        image.layout.display = None
    for w in widgets.values():
        w.observe(redraw, names="value")
    box = ExploreBox([W.HBox(list(widgets.values()), layout=W.Layout(flex_flow="row wrap")), error, image])
    box.figure_state = state
    redraw()
    box._show()
    return box
