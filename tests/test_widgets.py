"""pputils.interactive.widgets.explore: ipywidgets in a kernel, the kernel-free explorer on the static site."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import ipywidgets as W  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from pputils.interactive import explorer
from pputils.interactive import widgets  # noqa: E402
from pputils.interactive.widgets import Slider, explore  # noqa: E402

calls: list[dict] = []


def fig_demo(k1: float = 1.0, k2: float = 2.0, law: str = "3.3") -> "plt.Figure":
    calls.append({"k1": k1, "k2": k2, "law": law})
    if k1 <= 0:
        raise ValueError("k1 must be positive")
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [k1, k2])
    return fig


@pytest.fixture(autouse=True)
def fresh(monkeypatch):
    calls.clear()
    widgets._used_ids.clear()
    monkeypatch.delenv(explorer.STATIC_ENV, raising=False)
    yield
    plt.close("all")


def test_slider_checks_its_value():
    assert Slider(0, 1, 0.1, 0.5) == (0, 1, 0.1, 0.5)
    with pytest.raises(ValueError):
        Slider(0, 1, 0.1, 2)


def test_live_mode_builds_ipywidgets_and_redraws():
    box = explore(fig_demo, fixed={"k2": 3.0}, k1=(0.1, 5, 0.1, 1.0), law=["3.3", "3.5"])
    assert isinstance(box, W.VBox)
    controls, error, out = box.children
    slider, dropdown = controls.children
    assert isinstance(slider, W.FloatSlider) and slider.value == 1.0
    assert isinstance(dropdown, W.Dropdown) and dropdown.value == "3.3"
    assert calls[-1] == {"k1": 1.0, "k2": 3.0, "law": "3.3"}
    slider.value = 2.0
    assert calls[-1]["k1"] == 2.0
    slider.min = -1.0
    slider.value = -0.5
    assert "k1 must be positive" in error.value


def test_an_unexpected_error_is_shown_with_its_traceback():
    def broken(k1: float = 1.0):
        fig, ax = plt.subplots()
        if k1 > 1:
            raise KeyError("a bug")
        return fig

    box = explore(broken, k1=(0.5, 2.0, 0.5, 1.0))
    slider = box.children[0].children[0]
    slider.value = 2.0
    assert "KeyError" in box.children[1].value and "Traceback" in box.children[1].value
    assert box.children[2].layout.display == "none"          # no stale figure beside it
    slider.value = 1.0
    assert box.children[1].value == "" and box.children[2].layout.display is None


def test_static_mode_shows_no_widget(monkeypatch):
    monkeypatch.setenv(explorer.STATIC_ENV, "1")
    from ipywidgets.widgets import widget

    before = len(widget._instances)
    view = explore(fig_demo, static={"k1": [0.5, 2.0], "k2": [1.0, 2.0]}, k1=(0.1, 5, 0.1, 1.0))
    assert isinstance(view, widgets.StaticView)
    assert not isinstance(view, W.Widget) and len(widget._instances) == before
    ex = view.explorer
    assert ex.params == ("k1", "k2") and ex.values[0] == (0.5, 1.0, 2.0)   # the slider default inserted
    assert ex.defaults == (1, 1)                                              # k2 from the signature
    assert ex.mode == "grid" and len(ex.frames) == 6
    assert view._bundle()["text/html"] == view.html and "<input type=\"range\"" in view.html


def test_static_mode_without_static_values_uses_the_slider_ranges(monkeypatch):
    monkeypatch.setenv(explorer.STATIC_ENV, "1")
    view = explore(fig_demo, k1=(-1, 3, 0.5, 1.0), law=["3.3", "3.5"])
    assert view.explorer.values == ((-1.0, 0.0, 1.0, 2.0, 3.0), ("3.3", "3.5"))
    assert view.explorer.frames[(0, 0)].error == "ValueError: k1 must be positive"


def test_static_names_must_be_parameters():
    with pytest.raises(ValueError, match="k9"):
        explore(fig_demo, static={"k9": [1, 2]}, k1=(0.1, 5, 0.1, 1.0))


def test_same_explorer_twice_gets_distinct_ids(monkeypatch):
    monkeypatch.setenv(explorer.STATIC_ENV, "1")
    a = explore(fig_demo, static={"k1": [1.0, 2.0]})
    b = explore(fig_demo, static={"k1": [1.0, 2.0]})
    assert b.explorer.uid == a.explorer.uid + "-2"
    assert a.html.replace(a.explorer.uid, "X") == b.html.replace(b.explorer.uid, "X")


def test_displayed_once_per_cell(monkeypatch):
    shown = []
    monkeypatch.setattr(widgets, "display", lambda obj, raw=False: shown.append(obj))
    monkeypatch.setattr(widgets, "_cell", lambda: 7)
    monkeypatch.setenv(explorer.STATIC_ENV, "1")
    view = explore(fig_demo, static={"k1": [1.0]})
    assert len(shown) == 1
    view._ipython_display_()                 # the cell's echo of the returned object
    assert len(shown) == 1
    monkeypatch.setattr(widgets, "_cell", lambda: 8)
    view._ipython_display_()                 # shown again from a later cell
    assert len(shown) == 2


def test_live_explorer_updates_fig_3_10_in_place():
    from pputils import figures

    box = explore(figures.fig_3_10, k2=(1.0, 40.0, 1.0, 20.0), l_g=(0.5, 8.0, 0.5, 4.0))
    controls, error, image = box.children
    k2, l_g = controls.children
    fig = box.figure_state["fig"]
    assert fig is not None and hasattr(fig, "pputils_update")
    first = image.value
    assert first[:4] == b"\x89PNG"
    k2.value = 10.0
    assert box.figure_state["fig"] is fig, "the same figure is kept"
    assert image.value != first and "k2=10" in fig.pputils_provenance
    # the kept figure shows what a new figure for these values shows
    fresh = figures.fig_3_10(k2=10.0)
    for mine, new in zip(fig.axes, fresh.axes):
        a = [ln.get_ydata() for ln in mine.get_lines() if getattr(ln, "pputils_name", None)]
        b = [ln.get_ydata() for ln in new.get_lines() if getattr(ln, "pputils_name", None)]
        assert len(a) == len(b) and all((x == y).all() for x, y in zip(a, b))


def test_live_update_draws_only_the_data_while_the_views_hold():
    import numpy as np

    from pputils import figures
    from pputils.figures import plotting

    fig = plotting.detach(figures.fig_3_10())
    plotting.freeze_layout(fig, widgets.LIVE_DPI)

    def move(**values):
        before = plotting.views(fig)
        fig.pputils_update(**values)
        return plotting.draw_live(fig, before), before

    assert move(k2=20.5)[0] == "full"                 # the first move draws the frame it keeps
    how, before = move(k2=21.0)
    assert how == "blit" and plotting.views(fig) == before
    blit = np.asarray(fig.canvas.buffer_rgba()).copy()
    fig.canvas.draw()
    rows, cols = np.nonzero((blit != np.asarray(fig.canvas.buffer_rgba())).any(axis=2))
    x, y = cols + 0.5, fig.canvas.get_width_height()[1] - rows - 0.5     # display coordinates

    def on_edge(b, d=2.0):
        inside_x, inside_y = (b.x0 - d <= x) & (x <= b.x1 + d), (b.y0 - d <= y) & (y <= b.y1 + d)
        return (inside_y & ((abs(x - b.x0) <= d) | (abs(x - b.x1) <= d))) | \
               (inside_x & ((abs(y - b.y0) <= d) | (abs(y - b.y1) <= d)))
    edge = np.zeros(x.shape, bool)
    for ax in fig.axes:
        edge |= on_edge(ax.bbox)
    assert edge.all(), f"{(~edge).sum()} pixels of the blit differ from a full draw off the axes' edges"
    inputs = fig.axes[1]
    lo, hi = inputs.get_ylim()                        # a kept view marks what leaves it, and only that
    out = {ln for ln in inputs.get_lines() if getattr(ln, "pputils_name", None) and not lo <= np.nanmin(ln.get_ydata()) <= np.nanmax(ln.get_ydata()) <= hi}
    assert {c[0] for c in getattr(inputs, "pputils_clipped", [])} == out
    how, before = move(k2=1.0)                        # a longer run: the time axis must grow
    assert how == "full" and plotting.views(fig)[0][0][1] > before[0][0][1]


def test_live_explorer_hides_the_stale_figure_on_error():
    from pputils import figures

    box = explore(figures.fig_3_10, l_g=(-1.0, 8.0, 0.5, 4.0))
    controls, error, image = box.children
    l_g = controls.children[0]
    l_g.value = -1.0                         # bad decay rate: ValueError
    assert "ValueError" in error.value and image.layout.display == "none"
    assert box.figure_state["fig"] is None
    l_g.value = 2.0
    assert error.value == "" and image.layout.display is None and box.figure_state["fig"] is not None


# Every explorer of the book in a real kernel, moved from a later cell as a student moves it (the
# inline backend acts when a cell ends, which a test within one cell never sees): the browser
# suite's tests/browser/live_lab.py, after Run All on each notebook in JupyterLab.
