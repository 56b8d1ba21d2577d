"""The kernel-free explorer of the static site (pputils.interactive.explorer)."""
from __future__ import annotations

import base64
import io
import json
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from pputils import figures  # noqa: E402
from pputils.interactive import explorer  # noqa: E402
from pputils.simulation import SimulationError  # noqa: E402


def line_figure(a: float = 1.0, b: float = 2.0, style: str = "-") -> "plt.Figure":
    """A cheap figure whose pixels depend on every parameter; a < 0 is infeasible."""
    if a < 0:
        raise ValueError(f"a = {a} must be >= 0")
    if b > 100:
        raise SimulationError("diverged", 1.0)
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, a, b], style)
    ax.set_ylim(-1, 10)
    fig.pputils_provenance = f"test | a={a}, b={b}, style={style}"
    return fig


line_figure.figure_number = "9.1"


def payload(html: str) -> dict:
    m = re.search(r'<script type="application/json" class="pp-explorer-data">(.*?)</script>', html, re.S)
    assert m, "no data block"
    return json.loads(m.group(1))


def test_grid_has_every_combination():
    ex = explorer.build(line_figure, {"a": [0.0, 1.0, 3.0], "b": [2.0, 5.0]}, {"a": 1.0, "b": 2.0})
    assert ex.mode == "grid"
    assert set(ex.frames) == {(i, j) for i in range(3) for j in range(2)}
    assert ex.defaults == (1, 0)
    assert ex.frames[(2, 1)].values == {"a": 3.0, "b": 5.0}
    assert ex.frames[(2, 1)].provenance == "test | a=3.0, b=5.0, style=-"
    srcs = {f.src for f in ex.frames.values()}
    assert len(srcs) == 6, "frames of different values must differ"


def test_every_combination_also_of_many_values():
    ex = explorer.build(line_figure, {"a": [0.0, 1.0, 2.0, 3.0], "b": [2.0, 4.0, 6.0], "style": ["-", "--"]},
                        {"a": 1.0, "b": 2.0})
    assert ex.mode == "grid" and len(ex.frames) == 24
    assert payload(ex.html())["mode"] == "grid"
    assert set(payload(ex.html())["frames"]) == {f"{i}-{j}-{k}" for i in range(4) for j in range(3) for k in range(2)}


def test_too_many_combinations_are_refused():
    with pytest.raises(ValueError, match="exceed 5"):
        explorer.build(line_figure, {"a": [0.0, 1.0, 2.0], "b": [2.0, 3.0]}, max_frames=5)


def test_frames_as_files_next_to_the_page(tmp_path):
    ex = explorer.build(line_figure, {"a": [0.0, 1.0], "b": [2.0, 5.0]}, {"a": 1.0, "b": 2.0}, out_dir=str(tmp_path))
    folder = tmp_path / ex.uid
    assert sorted(p.name for p in folder.iterdir()) == ["0-0.png", "0-1.png", "1-0.png", "1-1.png"]
    html = ex.html()
    assert "data:image" not in html and f'data-folder="{ex.uid}"' in html
    assert payload(html)["frames"]["1-1"]["src"] == "1-1.png"
    assert ex.nbytes == 0 and len(html) < 6000
    assert (folder / "1-1.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_frames_are_drawn_at_twice_their_css_size(tmp_path):
    ex = explorer.build(line_figure, {"a": [1.0]}, out_dir=str(tmp_path))
    w, h = ex.frames[(0,)].size
    assert explorer.DENSITY == 2 and w > 300
    assert f'width="{w // 2}"' in ex.html()


def test_environment_names_the_frames_folder(tmp_path, monkeypatch):
    monkeypatch.setenv(explorer.FRAMES_ENV, str(tmp_path))
    ex = explorer.build(line_figure, {"a": [1.0, 2.0]})
    assert (tmp_path / ex.uid / "1.png").is_file()


def _crossing_simulate(law, q0, t_final=None, **kw):
    """pputils.simulate, except that every run longer than 0.3 s 'crosses' gamma's bound at 0.3 s."""
    from pputils import simulate
    from pputils.simulation import BoundViolation

    if t_final is None or t_final >= 0.3:
        raise BoundViolation("law 3.3: gamma reached its bound at t = 0.3 s", 0.3, "gamma")
    return simulate(law, q0, t_final=t_final, **kw)


def crossing_figure(k1: float = 1.0) -> "plt.Figure":
    from pputils.figures import plotting, polar

    if plotting.crossings_shown():
        res = plotting.simulate_to_crossing(_crossing_simulate, "3.3", (-1.0, -1.0, 0.0), k1=k1)
    else:
        res = _crossing_simulate("3.3", (-1.0, -1.0, 0.0), k1=k1)
    return polar._states_inputs_path(res, "test")


def test_a_bound_crossing_shows_the_run_up_to_it():
    from pputils.simulation import BoundViolation

    with pytest.raises(BoundViolation):       # a plain call still raises
        crossing_figure()
    ex = explorer.build(crossing_figure, {"k1": [1.0, 2.0]})
    frame = ex.frames[(0,)]
    assert frame.src is not None and frame.error is None, "a crossing is a frame, not a blank"
    assert frame.note == "$\\gamma$ reached its bound at t = 0.3 s: run stopped"
    assert payload(ex.html())["frames"]["0"]["note"] == frame.note


def test_the_crossing_is_marked_on_every_panel():
    from pputils.figures import plotting

    with plotting.show_crossings():
        fig = crossing_figure()
    for ax in fig.axes:
        marks = [ln for ln in ax.get_lines() if ln.get_gid() == "pp-stop"]
        assert marks and all(ln.get_marker() == "X" for ln in marks)
    assert fig._suptitle.get_text().startswith("$\\gamma$ reached its bound")


def test_default_missing_from_values_is_inserted_in_order():
    ex = explorer.build(line_figure, {"a": [0.0, 3.0]}, {"a": 1.5})
    assert ex.values == ((0.0, 1.5, 3.0),)
    assert ex.defaults == (1,)


def test_infeasible_values_show_the_error():
    ex = explorer.build(line_figure, {"a": [-1.0, 1.0], "b": [2.0, 200.0]}, {"a": 1.0, "b": 2.0})
    bad = ex.frames[(0, 0)]
    assert bad.src is None and bad.error == "ValueError: a = -1.0 must be >= 0"
    assert ex.frames[(1, 1)].error == "SimulationError: diverged"
    data = payload(ex.html())
    assert data["frames"]["0-0"]["error"].startswith("ValueError")


def test_unexpected_errors_are_not_hidden():
    def broken(a: float = 1.0):
        raise ZeroDivisionError("bug")

    with pytest.raises(ZeroDivisionError):
        explorer.build(broken, {"a": [1.0]})


def test_html_is_deterministic_and_self_contained():
    static = {"a": [0.0, 2.0], "style": ["-", "--"]}
    one = explorer.build(line_figure, static, {"a": 0.0}).html()
    two = explorer.build(line_figure, static, {"a": 0.0}).html()
    assert one == two
    assert re.search(r"https?://", one) is None, "the explorer must load nothing"
    assert one.count('type="range"') == 2
    uid = re.search(r'<div class="pp-explorer" id="(ppx-[0-9a-f]{12})"', one).group(1)
    assert f'getElementById("{uid}")' in one
    assert 'data-figure="9.1"' in one and "Explore Figure 9.1" in one
    assert "precomputed frames" in one and "open the notebook in a live kernel (make lab" in one


def test_uid_depends_on_values():
    a = explorer.build(line_figure, {"a": [0.0, 2.0]})
    b = explorer.build(line_figure, {"a": [0.0, 3.0]})
    assert a.uid != b.uid


def test_frames_are_small_palette_pngs_without_metadata():
    from PIL import Image

    ex = explorer.build(line_figure, {"a": [1.0]})
    src = ex.frames[(0,)].src
    assert src.startswith("data:image/png;base64,")
    img = Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1])))
    assert img.mode == "P" and len(img.getpalette()) // 3 <= explorer.COLORS
    assert "Software" not in img.info
    assert len(src) < 60_000


def test_script_does_not_break_out_of_its_json_block():
    def nasty(a: float = 1.0):
        raise ValueError("</script><script>alert(1)</script>")

    html = explorer.build(nasty, {"a": [1.0]}).html()
    assert html.count("</script>") == 2


def test_empty_static_is_rejected():
    with pytest.raises(ValueError, match="at least one"):
        explorer.build(line_figure, {})
    with pytest.raises(ValueError, match="no values"):
        explorer.build(line_figure, {"a": []})


@pytest.mark.parametrize("value, on", [("1", True), ("yes", True), ("0", False), ("", False), (None, False)])
def test_static_mode_follows_the_environment(monkeypatch, value, on):
    if value is None:
        monkeypatch.delenv(explorer.STATIC_ENV, raising=False)
    else:
        monkeypatch.setenv(explorer.STATIC_ENV, value)
    assert explorer.static_mode() is on


def test_sphinx_setup_turns_static_mode_on_and_drops_the_cdn_stylesheet(monkeypatch):
    from docutils import nodes

    monkeypatch.delenv(explorer.STATIC_ENV, raising=False)
    hooks = {}

    class App:
        def connect(self, event, fn):
            hooks[event] = fn

    assert explorer.setup(App())["parallel_read_safe"]
    assert explorer.static_mode()
    link = ('<link rel="stylesheet"\nhref="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/'
            'font-awesome.min.css">')
    doc = nodes.section()
    doc += nodes.raw("", link + "\n<div class='animation'></div>", format="html")
    hooks["doctree-read"](None, doc)
    text = doc.children[0].astext()
    assert "maxcdn" not in text and "<div class='animation'></div>" in text


def test_sphinx_source_read_drops_saved_widget_state(tmp_path):
    hooks = {}

    class App:
        class env:  # noqa: N801
            @staticmethod
            def doc2path(docname):
                return str(tmp_path / (docname + (".ipynb" if docname.startswith("nb") else ".md")))

        def connect(self, event, fn):
            hooks[event] = fn

    explorer.setup(App())
    nb = {"cells": [], "metadata": {"kernelspec": {"name": "python3"}, "widgets": {"state": {}}}, "nbformat": 4}
    source = [json.dumps(nb)]
    hooks["source-read"](App(), "nb_ch3", source)
    assert json.loads(source[0])["metadata"] == {"kernelspec": {"name": "python3"}}
    markdown = ['{"widgets": 1}']
    hooks["source-read"](App(), "page", markdown)
    assert markdown == ['{"widgets": 1}']


def test_sphinx_pages_load_images_lazily(monkeypatch):
    monkeypatch.setenv(explorer.STATIC_ENV, "0")   # restored after setup() sets it
    hooks = {}

    class App:
        def connect(self, event, fn):
            hooks[event] = fn

    explorer.setup(App())
    ctx = {"body": '<p><img src="a.png" alt="a"><img loading="eager" src="b.png"></p>'}
    hooks["html-page-context"](None, "book/ch3", "page.html", ctx, None)
    assert ctx["body"] == '<p><img loading="lazy" src="a.png" alt="a"><img loading="eager" src="b.png"></p>'


def test_sphinx_fills_the_path_from_the_page_to_the_frames(monkeypatch):
    from docutils import nodes

    monkeypatch.setenv(explorer.STATIC_ENV, "0")
    hooks = {}

    class App:
        def connect(self, event, fn):
            hooks[event] = fn

    explorer.setup(App())
    doc = nodes.section()
    doc += nodes.raw("", '<div class="pp-explorer" id="ppx-1" data-figure="3.10" data-mode="grid" '
                         'data-folder="ppx-1" data-base="" style="">', format="html")
    hooks["doctree-resolved"](None, doc, "book/ch3_polar")
    assert 'data-base="../"' in doc.children[0].astext()


def scaled_figure(scale: float = 1.0) -> "plt.Figure":
    """A figure whose tick labels widen with ``scale`` (2 digits at 1, 6 at 1e5)."""
    from pputils.figures import plotting
    fig, axes = plotting.new_figure(1, 2, width=6.0, squeeze=False)
    for ax in axes[0]:
        ax.plot([0, 1, 2], [0, -scale, 2 * scale], label="curve")
        ax.set_ylabel("y [m]")
        ax.legend(loc="best")
    return plotting.provenance(fig, note=f"scale={scale}")


def test_frames_reuse_the_first_frames_layout_only_where_they_fit():
    """A frame is drawn in the layout of the explorer's first (default) frame, with no layout
    pass, unless its texts would not fit it: then it gets its own."""
    ex = explorer.build(scaled_figure, {"scale": [1.0, 2.0, -1e5]}, {"scale": 1.0})
    first, same, wide = (ex.frames[(i,)] for i in range(3))   # -1e5: 7-character tick labels
    assert first.layout is not None and same.layout is None and wide.layout is not None
    assert same.size == first.size


@pytest.mark.parametrize("values", [{"k2": 30.0}, {"l_g": 8.0}])
def test_a_frame_in_a_reused_layout_stays_readable(values):
    """Fig 3.10 at other gains, drawn in the default frame's layout: no texts overlap and no
    legend covers data (the checks of the book's figures)."""
    from pputils import figures
    from pputils.figures import plotting
    _, layout = explorer.draw(figures.fig_3_10, {}, {}, explorer.DPI)
    fig, used = explorer.draw(figures.fig_3_10, values, {}, explorer.DPI, layout)
    assert used is layout
    assert plotting.overlapping_texts(fig) == []
    assert [plotting.legend_overlap(ax) for ax in fig.axes] == [0] * len(fig.axes)


def test_frames_are_the_same_bytes_on_one_and_two_processes(monkeypatch):
    """The frames drawn in forked workers (the book build) equal those drawn in one process."""
    static = {"rho0": [5.0, 10.0, 20.0], "M": [0.5, 0.8, 1.0]}
    frames = {}
    for jobs in ("1", "2"):
        monkeypatch.setenv(explorer.JOBS_ENV, jobs)
        frames[jobs] = [(f.src, f.error) for f in explorer.build(figures.fig_2_2, static).frames.values()]
    assert frames["1"] == frames["2"] and all(src for src, _ in frames["1"])


def titled_figure(scale: float = 1.0) -> "plt.Figure":
    """Two panels with left titles, as the book's figures have; a small ``scale`` gives the y axis
    an offset text ("1e-5") under the first panel's title."""
    fig, axs = plt.subplots(1, 2, figsize=(5, 2.5), layout="constrained")
    for i, ax in enumerate(axs):
        ax.plot([0, 1, 2], [1 + 1e-5 * scale * i, 1 + 3e-5 * scale, 1 + 2e-5 * scale] if i == 0 else [0, scale, 1])
        ax.set_title(f"({'ab'[i]}) a long panel title", loc="left")
    return fig


@pytest.mark.parametrize("scale", [1e5, 1.0], ids=["plain", "offset-text"])
def test_a_frame_in_a_given_layout_has_the_bytes_of_a_full_draw(scale):
    """A frame drawn in an earlier frame's layout, its titles left where they are when no offset
    text or top label lies under one (:func:`pputils.interactive.explorer.draw`), has the bytes of
    the same figure drawn in that layout with matplotlib's title placement."""
    from pputils.figures.plotting import detach, draw_in, render_live

    _, layout = explorer.draw(titled_figure, {"scale": 2e5}, {}, explorer.DPI)
    fast, used = explorer.draw(titled_figure, {"scale": scale}, {}, explorer.DPI, layout)
    assert used is layout
    full = draw_in(detach(titled_figure(scale)), layout, explorer.DPI)
    assert full.axes[0].yaxis.offsetText.get_text() == ("" if scale > 1 else "1e−5+1")
    assert render_live(fast) == render_live(full)


def test_single_page_build_takes_the_html_builds_frames(tmp_path) -> None:
    """``make pdf`` after ``make book``: the single page's explorers get the frames of _build/html."""
    from types import SimpleNamespace

    from pputils.interactive.explorer import _frames_of_html_build

    single, frames = tmp_path / "singlehtml", tmp_path / "html" / "_explorer" / "ppx-1"
    (single / "_explorer").mkdir(parents=True)
    frames.mkdir(parents=True)
    (frames / "0.png").write_bytes(b"png")
    (single / "index.html").write_text('<div class="pp-explorer" id="ppx-1" data-folder="ppx-1">')
    app = SimpleNamespace(builder=SimpleNamespace(name="singlehtml"), outdir=str(single))
    _frames_of_html_build(app, None)
    assert (single / "_explorer" / "ppx-1" / "0.png").read_bytes() == b"png"
    (single / "index.html").write_text('<div class="pp-explorer" id="ppx-2" data-folder="ppx-2">')
    with pytest.raises(RuntimeError, match="1 explorers have frames neither"):
        _frames_of_html_build(app, None)
