"""Kernel-free explorer of a figure function, for the static book site.

Readers of the built site have no Python kernel, so ipywidgets there cannot redraw.
:func:`build` precomputes a figure over every combination of a few values of its
parameters and :meth:`StaticExplorer.html` writes one HTML block: a range slider per
parameter and a short inline script that shows the frame of the sliders' combination.
:func:`pputils.interactive.widgets.explore` shows this block instead of its ipywidgets when
:func:`static_mode` is on (the book build turns it on).

Frames
    Every combination of the values is precomputed (at most ``MAX_FRAMES``). In the book
    build the frames are PNG files next to the pages (``_build/html/_explorer/<uid>/i-j-k.png``,
    written by the kernel into :data:`FRAMES_ENV`, set by the Sphinx extension) and the page
    fetches a frame only when it is shown, so a page stays light however many frames its
    explorers have. Outside the build (no :data:`FRAMES_ENV`) they are inlined as base64.
    Frames are drawn at twice the CSS pixel size (crisp on high-density screens), each in the
    layout of the default frame when its texts fit it (one draw, no layout pass: :func:`draw`). A
    combination that crosses a performance bound shows the run up to the crossing, marked
    (:func:`pputils.figures.plotting.show_crossings`); an infeasible one shows its message.
Determinism
    The HTML is the same bytes on every run: PNG without a "Software" tag, reduced to a
    fixed palette, and element ids derived from a hash of the figure name and values.
Sphinx
    This module is also a Sphinx extension: listed in ``_config.yml``, its :func:`setup`
    sets ``PPUTILS_STATIC=1`` in the build process, which the kernels executing the
    notebooks inherit. It drops the widget state that a live run may have saved in a
    notebook's metadata (the site would otherwise load the ipywidgets manager and draw
    nothing with it), and the Font Awesome 4 stylesheet that matplotlib's
    ``to_jshtml`` links from a CDN: the theme's own Font Awesome draws the buttons, and
    the site loads nothing from the network.
"""
from __future__ import annotations

import base64
import hashlib
import html
import itertools
import json
import os
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import matplotlib.pyplot as plt

from ..simulation import SimulationError

__all__ = ["STATIC_ENV", "FRAMES_ENV", "static_mode", "Frame", "StaticExplorer", "build", "setup"]

#: environment variable that turns the static explorer on (any value but "" and "0")
STATIC_ENV = "PPUTILS_STATIC"
#: environment variable naming the folder the frames are written to (set by the Sphinx extension)
FRAMES_ENV = "PPUTILS_EXPLORER_DIR"
#: URL folder of the frames, relative to the site root
FRAMES_URL = "_explorer"
#: CSS pixels per inch of figure on the page (as the notebooks' figures, 90 dpi), capped by the column
CSS_DPI = 72
#: pixel density of the frames: 2 image pixels per CSS pixel
DENSITY = 2
#: resolution of the frames (dots per inch)
DPI = CSS_DPI * DENSITY
#: palette size of the frames (line plots lose nothing visible at 64 colours)
COLORS = 64
#: largest number of combinations of one explorer
MAX_FRAMES = 160

#: errors that mean "these values are infeasible", shown in place of a frame
INFEASIBLE = (ValueError, SimulationError)


def static_mode() -> bool:
    """Whether figures are being rendered for the static site (``PPUTILS_STATIC`` set)."""
    return os.environ.get(STATIC_ENV, "") not in ("", "0")


def _label(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class Frame:
    """One precomputed view: the values it was drawn with and an image or an error."""

    values: dict
    src: str | None = None        # data: URI of the PNG, or its file name in the explorer's folder
    error: str | None = None      # "ValueError: ..." when the values are infeasible
    provenance: str = ""          # fig.pputils_provenance, or the call with its values
    note: str = ""                # e.g. "gamma reached its bound at t = 1.2 s: run stopped"
    size: tuple = ()              # (width, height) of the PNG in pixels
    layout: tuple | None = field(default=None, repr=False, compare=False)   # its own layout, if it made one


def _key(key: tuple) -> str:
    return "-".join(map(str, key))


@dataclass(frozen=True)
class StaticExplorer:
    """Precomputed frames of ``name`` over every combination of ``values[i]`` of each ``params[i]``.

    ``frames`` maps a tuple of value indices (one per parameter) to its :class:`Frame`;
    ``defaults`` holds the index of each parameter's default value. ``folder`` is the
    frames' folder below :data:`FRAMES_URL` when they are files (``None``: inlined).
    """

    name: str
    title: str
    params: tuple[str, ...]
    values: tuple[tuple, ...]
    defaults: tuple[int, ...]
    mode: str                      # "grid": every combination
    frames: dict
    uid: str
    folder: str | None = None

    @property
    def nbytes(self) -> int:
        """Bytes the page itself carries for the frames (inlined URIs; 0 when they are files)."""
        return sum(len(f.src or "") for f in self.frames.values()) if self.folder is None else 0

    def html(self) -> str:
        """The HTML block (deterministic)."""
        start = self.frames[self.defaults]
        rows = []
        for i, (name, vals) in enumerate(zip(self.params, self.values)):
            rows.append(
                f'<label class="pp-explorer-param"><code>{html.escape(name)}</code> '
                f'<input type="range" class="pp-explorer-slider" min="0" max="{len(vals) - 1}" step="1" '
                f'value="{self.defaults[i]}" data-param="{html.escape(name)}" aria-label="{html.escape(name)}"> '
                f'<output>{html.escape(_label(vals[self.defaults[i]]))}</output></label>')
        data = {
            "mode": self.mode,
            "defaults": list(self.defaults),
            "labels": [[_label(v) for v in vals] for vals in self.values],
            "frames": {_key(k): {"src": f.src, "error": f.error, "provenance": f.provenance, "note": f.note}
                       for k, f in self.frames.items()},
        }
        payload = json.dumps(data, sort_keys=True, separators=(",", ":")).replace("</", "<\\/")
        note = (f"{len(self.frames)} precomputed frames, every combination of the values; "
                "open the notebook in a live kernel (make lab, see the README) for full control.")
        sizes = [f.size for f in self.frames.values() if f.size]
        width = max(w for w, _ in sizes) // DENSITY if sizes else None
        height = max(h for _, h in sizes) // DENSITY if sizes else None
        dims = f' width="{width}" height="{height}"' if width else ""
        if start.src is None:
            first = ""
        elif self.folder is None:
            first = f' src="{start.src}"'
        else:   # resolved against the page by the script (data-base), never inlined
            first = ""
        folder = "" if self.folder is None else f' data-folder="{html.escape(self.folder)}"'
        return "\n".join([
            f'<div class="pp-explorer" id="{self.uid}" data-figure="{html.escape(self.name)}" '
            f'data-mode="{self.mode}"{folder} data-base="" style="{_STYLE}">',
            f'<div class="pp-explorer-title" style="font-weight:600">{html.escape(self.title)}</div>',
            '<div class="pp-explorer-controls" style="display:flex;flex-wrap:wrap;gap:0.3em 1.5em">',
            *rows,
            "</div>",
            f'<div class="pp-explorer-note-stop" style="color:#b00020"{"" if start.note else " hidden"}>'
            f'{html.escape(start.note)}</div>',
            f'<img class="pp-explorer-frame" alt="{html.escape(self.title)}"{dims} '
            f'style="max-width:100%;height:auto" decoding="async" loading="lazy"{first}{" hidden" if start.src is None else ""}>',
            f'<div class="pp-explorer-error" style="color:#b00020"{"" if start.error else " hidden"}>'
            f'{html.escape(start.error or "")}</div>',
            f'<div class="pp-explorer-provenance" style="font-size:0.8em;color:#555">'
            f'{html.escape(start.provenance)}</div>',
            f'<div class="pp-explorer-note" style="font-size:0.8em;color:#555;font-style:italic">{note}</div>',
            f'<script type="application/json" class="pp-explorer-data">{payload}</script>',
            f"<script>{_SCRIPT % json.dumps(self.uid)}</script>",
            "</div>",
        ])


_STYLE = "border:1px solid #ddd;border-radius:4px;padding:0.5em;margin:0.5em 0"

# Plain ES5, no globals, no AMD: runs the same with or without require.js and MathJax.
# Frames that are files are fetched when shown: the page's folder (data-base, filled by the
# Sphinx extension; else the page's data-content_root) + _explorer/<uid>/<i-j-k>.png.
_SCRIPT = """(function (root) {
  if (!root) return;
  var data = JSON.parse(root.querySelector("script.pp-explorer-data").textContent);
  var sliders = root.querySelectorAll("input.pp-explorer-slider");
  var img = root.querySelector("img.pp-explorer-frame");
  var err = root.querySelector(".pp-explorer-error");
  var stop = root.querySelector(".pp-explorer-note-stop");
  var prov = root.querySelector(".pp-explorer-provenance");
  var folder = root.getAttribute("data-folder");
  var base = root.getAttribute("data-base");
  if (!base) base = document.documentElement.getAttribute("data-content_root") || "";
  function url(src) { return folder ? base + "%s/" + folder + "/" + src : src; }
  function show() {
    var key = [];
    for (var i = 0; i < sliders.length; i++) {
      key.push(sliders[i].value);
      sliders[i].nextElementSibling.textContent = data.labels[i][+sliders[i].value];
    }
    var f = data.frames[key.join("-")];
    if (f.src) { img.src = url(f.src); }
    img.hidden = !f.src;
    err.hidden = !f.error;
    err.textContent = f.error || "";
    stop.hidden = !f.note;
    stop.textContent = f.note || "";
    prov.textContent = f.provenance;
    root.setAttribute("data-key", key.join("-"));
  }
  for (var i = 0; i < sliders.length; i++) {
    sliders[i].addEventListener("input", show);
  }
  show();
})(document.getElementById(%%s));""" % FRAMES_URL


def _uid(name: str, params: Sequence[str], values: Sequence[Sequence], defaults: Sequence[int],
         fixed: dict) -> str:
    text = repr((name, tuple(params), tuple(map(tuple, values)), tuple(defaults), sorted(fixed.items())))
    return "ppx-" + hashlib.sha1(text.encode()).hexdigest()[:12]


def _stop_note(fig) -> str:
    """The red note of a figure whose run stopped at a bound crossing (its suptitle), if any."""
    sup = getattr(fig, "_suptitle", None)
    return sup.get_text() if sup is not None and sup.get_color() == "#c00000" else ""


def draw(figure: Callable[..., "plt.Figure"], values: dict, fixed: dict, dpi: float,
         layout: tuple | None = None) -> tuple["plt.Figure", tuple]:
    """``figure(**values, **fixed)``, out of pyplot, drawn once at ``dpi``; returns it and its layout.

    Given the ``layout`` that ``draw`` returned for an earlier figure of the same function,
    the figure is drawn in it with no layout pass and its legends where that figure has
    them, about half the cost; a figure that would not fit it (wider tick labels, a legend
    on its data: :func:`pputils.figures.plotting.fits`) is laid out anew (:func:`lay_out`).
    In a given layout the axes titles stay at the top of their axes, where matplotlib puts them
    unless an offset text ("1e-5"), top ticks or a top axis label lie under them: it measures
    every tick label to find out, on each draw (about a tenth of a frame); a frame with one of
    those is drawn again with matplotlib's placement. The frames are the same bytes either way.
    """
    from ..figures.plotting import detach, draw_in, fits, fixed_legends, show_crossings

    with show_crossings(), fixed_legends(layout and layout[3]):
        fig = detach(figure(**values, **fixed))
    if layout is not None:
        auto = [ax for ax in fig.axes if ax._autotitlepos is not False]
        for ax in auto:
            ax._autotitlepos = False
        draw_in(fig, layout, dpi)
        if any(ax.yaxis.offsetText.get_text() or ax.xaxis.get_label_position() == "top"
               or ax.xaxis.get_ticks_position() in ("top", "unknown") for ax in auto):   # matplotlib's cases
            for ax in auto:
                ax._autotitlepos = True
            draw_in(fig, layout, dpi)
        if fits(fig):
            return fig, layout
        plt.close(fig)                       # rebuilt, with its own legend check
        with show_crossings():
            fig = detach(figure(**values, **fixed))
    return fig, lay_out(fig, dpi)


#: room a frame's layout leaves between panels (points; constrained layout's default is 3) and
#: around the figure (inches): the other frames' tick labels, a little wider than the first's,
#: still fit it, so few frames need a layout of their own (of Fig 3.3's 27 frames, 11 did with
#: the defaults, each at about three times the cost; none do with these)
FRAME_GAP_PT, FRAME_MARGIN_IN = 8.0, 0.25


def lay_out(fig: "plt.Figure", dpi: float) -> tuple:
    """Lay ``fig`` out once at ``dpi``, with room for the other frames (:data:`FRAME_GAP_PT`),
    and draw it; returns the layout :func:`draw` reuses
    (:func:`pputils.figures.plotting.frozen_layout`)."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from ..figures.plotting import draw_in, frozen_layout

    if isinstance(engine := fig.get_layout_engine(), ConstrainedLayoutEngine):
        engine.set(w_pad=FRAME_GAP_PT / 72, h_pad=FRAME_GAP_PT / 72)
    layout = frozen_layout(fig, dpi, margin=FRAME_MARGIN_IN)
    draw_in(fig, layout, dpi)
    return layout


def _frame(figure: Callable[..., "plt.Figure"], values: dict, fixed: dict, dpi: int,
           folder: str | None = None, key: tuple = (), layout: tuple | None = None) -> Frame:
    """One frame: the figure for ``values`` drawn by :func:`draw`, in ``layout`` when it fits."""
    from ..figures.plotting import render_live

    call = ", ".join(f"{k}={_label(v)}" for k, v in values.items())
    try:
        fig, used = draw(figure, values, fixed, dpi, layout)
    except INFEASIBLE as exc:
        return Frame(values, error=f"{type(exc).__name__}: {exc}", provenance=call)
    try:
        png = render_live(fig, COLORS)
        size = _png_size(png)
        if folder is None:
            src = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
        else:
            src = _key(key) + ".png"
            path = os.path.join(folder, src)
            tmp = path + ".tmp"
            with open(tmp, "wb") as fh:
                fh.write(png)
            os.replace(tmp, path)
        return Frame(values, src=src, provenance=getattr(fig, "pputils_provenance", call), note=_stop_note(fig),
                     size=size, layout=None if used is layout else used)
    finally:
        plt.close(fig)


#: environment variable: number of processes that render frames (default: min(2, cores))
JOBS_ENV = "PPUTILS_EXPLORER_JOBS"


#: frames drawn in a row by one process; a frame that needs a layout of its own passes it on
CHUNK = 4


def _frame_chunk(chunk: tuple) -> list:
    jobs, layout = chunk
    frames = []
    for job in jobs:
        frames.append(_frame(*job, layout))
        layout = frames[-1].layout or layout
    return frames


def _render_all(jobs: list) -> list:
    """The frames of ``jobs``, in order; on two processes when there are enough of them.

    The first job is drawn here first. The others are drawn in runs of :data:`CHUNK`, each
    starting from the first frame's layout; a frame that does not fit the layout it is given
    lays itself out and hands that layout to the rest of its run (:func:`draw`). The runs are
    the same however many processes draw them, so the frames are too. The runs go to forked
    workers (``PPUTILS_EXPLORER_JOBS``, default 2; the book build, which executes two notebooks
    at a time, sets 1); one process when the figure cannot be pickled or fork is unavailable.
    """
    import multiprocessing
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    first = _frame(*jobs[0])
    chunks = [(jobs[i:i + CHUNK], first.layout) for i in range(1, len(jobs), CHUNK)]
    n = int(os.environ.get(JOBS_ENV, "0") or 0) or min(2, os.cpu_count() or 1)
    if n > 1 and len(chunks) >= 2 and "fork" in multiprocessing.get_all_start_methods():
        try:
            pickle.dumps(chunks[0])
        except Exception:  # a lambda or closure: render here
            n = 1
        if n > 1:
            with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("fork")) as pool:
                return [first, *itertools.chain.from_iterable(pool.map(_frame_chunk, chunks))]
    return [first, *itertools.chain.from_iterable(map(_frame_chunk, chunks))]


def _png_size(png: bytes) -> tuple[int, int]:
    import struct

    return struct.unpack(">II", png[16:24])


def build(figure: Callable[..., "plt.Figure"], static: dict, defaults: dict | None = None,
          fixed: dict | None = None, *, dpi: int = DPI, max_frames: int = MAX_FRAMES,
          title: str | None = None, out_dir: str | None = None) -> StaticExplorer:
    """Precompute the frames of ``figure`` over every combination of the values in ``static``.

    Parameters
    ----------
    figure : callable
        Returns a matplotlib Figure; called as ``figure(**values, **fixed)``.
    static : dict
        ``{name: [values]}``: the parameters the explorer varies, in slider order.
    defaults : dict, optional
        Default value of each parameter (where the sliders start); a default missing from
        its list is inserted (in order for numbers). Without one, a parameter starts at its
        first value.
    fixed : dict, optional
        Keyword arguments passed unchanged.
    dpi : int
        Frame resolution (:data:`DPI`: twice the CSS size).
    max_frames : int
        Largest number of combinations.
    title : str, optional
        Heading of the explorer; default "Explore Figure N.M" from ``figure.figure_number``.
    out_dir : str, optional
        Folder to write the frames into as files (``out_dir/<uid>/i-j-k.png``); default:
        the folder in :data:`FRAMES_ENV`, else the frames are inlined.

    Returns
    -------
    StaticExplorer

    Raises
    ------
    ValueError
        An empty ``static``, a parameter without values, or more than ``max_frames`` combinations.
    """
    if not static:
        raise ValueError("static explorer: give at least one parameter with its values")
    defaults, fixed = dict(defaults or {}), dict(fixed or {})
    params, values, start = [], [], []
    for name, vals in static.items():
        vals = list(vals)
        if not vals:
            raise ValueError(f"static explorer: no values for {name!r}")
        if name in defaults and defaults[name] not in vals:
            vals.append(defaults[name])
            if all(isinstance(v, (int, float)) for v in vals):
                vals.sort()
        params.append(name)
        values.append(tuple(vals))
        start.append(vals.index(defaults[name]) if name in defaults else 0)
    start = tuple(start)
    n_grid = 1
    for vals in values:
        n_grid *= len(vals)
    if n_grid > max_frames:
        raise ValueError(f"static explorer: {n_grid} combinations of {', '.join(params)} exceed {max_frames}; "
                         "give fewer values")
    name = getattr(figure, "__qualname__", repr(figure))
    number = getattr(figure, "figure_number", None)
    title = title or (f"Explore Figure {number}" if number else f"Explore {name}")
    uid = _uid(name, params, values, start, fixed)
    out_dir = out_dir if out_dir is not None else (os.environ.get(FRAMES_ENV) or None)
    folder = None
    if out_dir:
        folder = os.path.join(out_dir, uid)
        os.makedirs(folder, exist_ok=True)

    keys = list(itertools.product(*(range(len(v)) for v in values)))
    keys.remove(start)   # the default frame first: its layout is the others'
    keys.insert(0, start)
    jobs = [(figure, {p: values[i][k] for i, (p, k) in enumerate(zip(params, key))}, fixed, dpi, folder, key)
            for key in keys]
    frames = dict(sorted(zip(keys, _render_all(jobs))))
    return StaticExplorer(name=str(number or name), title=title, params=tuple(params), values=tuple(values),
                          defaults=start, mode="grid", frames=frames, uid=uid,
                          folder=None if folder is None else uid)


def _drop_cdn_links(app, doctree) -> None:
    from docutils import nodes

    from ..figures.plotting import CDN_STYLESHEET

    for node in doctree.findall(nodes.raw):
        if "html" in node.get("format", "").split() and CDN_STYLESHEET.search(node.astext()):
            node.replace(node.children[0], nodes.Text(CDN_STYLESHEET.sub("", node.astext())))


def _drop_saved_widget_state(app, docname: str, source: list[str]) -> None:
    if not str(app.env.doc2path(docname)).endswith(".ipynb"):
        return
    nb = json.loads(source[0])
    if nb.get("metadata", {}).pop("widgets", None) is not None:
        source[0] = json.dumps(nb)


_BASE = re.compile(r'(<div class="pp-explorer" [^>]*?data-base=")(")')


def _fill_base(app, doctree, docname: str) -> None:
    """Give each explorer the page's path to the site root, where ``_explorer/`` lies."""
    from docutils import nodes

    base = "../" * docname.count("/")
    for node in doctree.findall(nodes.raw):
        text = node.astext()
        if 'class="pp-explorer"' in text and 'data-base=""' in text:
            node.replace(node.children[0], nodes.Text(_BASE.sub(lambda m: m.group(1) + base + m.group(2), text)))


_IMG = re.compile(r"<img (?![^>]*\bloading=)")


def _lazy_images(app, pagename, templatename, context, doctree) -> None:
    """Every image of a page body loads when it nears the viewport (``loading="lazy"``), so a
    chapter page transfers only what is on screen when it opens (issue 12: at most 4 MB)."""
    body = context.get("body")
    if isinstance(body, str) and "<img " in body:
        context["body"] = _IMG.sub('<img loading="lazy" ', body)


def frames_dir(outdir: str) -> str:
    """Where the build writes the explorers' frames: ``<outdir>/_explorer``."""
    return os.path.join(str(outdir), FRAMES_URL)


def _singlehtml_uses_html_handlers(app) -> None:
    """The single-page builder (``make pdf``) draws every node the html builder draws.

    Sphinx looks a node's visitors up by builder name and falls back to the format
    ("html") only when no extension registered any for that name; sphinx-exercise
    registers some for "singlehtml", so myst-nb's hidden-cell nodes (html only) would
    have none there and the build would stop.
    """
    handlers = app.registry.translation_handlers
    if app.builder.name == "singlehtml" and "singlehtml" in handlers:
        handlers["singlehtml"] = {**handlers.get("html", {}), **handlers["singlehtml"]}


#: the theme's icon script (Font Awesome 6.5.2 as JavaScript, 1.5 MB on every page)
_FA_SCRIPT = re.compile(r'<script defer src="((?:\.\./)*)_static/scripts/fontawesome\.js\?digest=[0-9a-f]+"></script>')


def _light_icons(app, exception) -> None:
    """Serve the theme's icons from Font Awesome's CSS and web fonts instead of its script.

    pydata-sphinx-theme 0.17 puts Font Awesome 6.5.2 on every page as a 1.5 MB script that
    replaces each ``<i class="fa-...">`` with an SVG; the same version's stylesheet (vendored
    from npm by ``scripts/vendor-assets.sh`` into ``vendor/fontawesome``, about 0.1 MB) draws the
    same icons from a web font that loads only when an icon is shown. This keeps a chapter page
    under 4 MB when it opens (issue 12). Pages are rewritten after the build; a build without
    the vendored stylesheet keeps the script.
    """
    if exception is not None or app.builder.format != "html":
        return
    outdir = str(app.outdir)
    if not os.path.isfile(os.path.join(outdir, "vendor", "fontawesome", "css", "all.min.css")):
        return
    for folder, _, files in os.walk(outdir):
        for name in files:
            if not name.endswith(".html"):
                continue
            path = os.path.join(folder, name)
            with open(path, encoding="utf-8") as fh:
                text = fh.read()
            new = _FA_SCRIPT.sub(lambda m: f'<link rel="stylesheet" href="{m.group(1)}vendor/fontawesome/css/all.min.css" />',
                                 text)
            if new != text:
                with open(path, "w", encoding="utf-8") as fh:
                    fh.write(new)


#: the front page's link to the book's PDF (``make pdf`` copies it to the site root); without the
#: file the link loses its ``href`` (an ``<a>`` without one is not a link): :func:`link_pdf`
PDF_NAME = "pp-unicycle.pdf"
_PDF_ON = f'<a href="../{PDF_NAME}" download="{PDF_NAME}">'
_PDF_OFF = '<a class="pp-pdf-missing">'


def link_pdf(site, page: str = "book/index.html") -> bool:
    """Make ``page``'s PDF link live when ``site/pp-unicycle.pdf`` exists, dead otherwise; returns which."""
    path, live = os.path.join(str(site), page), os.path.isfile(os.path.join(str(site), PDF_NAME))
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        new = text.replace(*((_PDF_OFF, _PDF_ON) if live else (_PDF_ON, _PDF_OFF)))
        if new != text:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(new)
    return live


_FOLDER = re.compile(r'<div class="pp-explorer" [^>]*?data-folder="([^"]+)"')


def _frames_of_html_build(app, exception) -> None:
    """The single-page build (``make pdf``) takes the frames the html build wrote.

    After ``make book`` it reuses the executed notebooks (Sphinx's saved doctrees), so no kernel
    writes frames into its own ``_explorer/``: every explorer of its pages missing there is copied
    from ``_build/html/_explorer``. An explorer found in neither stops the build.
    """
    import shutil

    if exception is not None or app.builder.name != "singlehtml":
        return
    own, html_frames = frames_dir(app.outdir), frames_dir(os.path.join(os.path.dirname(str(app.outdir)), "html"))
    missing = []
    for folder, _, files in os.walk(str(app.outdir)):
        for name in files:
            if name.endswith(".html"):
                with open(os.path.join(folder, name), encoding="utf-8") as fh:
                    for uid in _FOLDER.findall(fh.read()):
                        if os.path.isdir(os.path.join(own, uid)) and os.listdir(os.path.join(own, uid)):
                            continue
                        if not os.path.isdir(os.path.join(html_frames, uid)):
                            missing.append(uid)
                            continue
                        shutil.copytree(os.path.join(html_frames, uid), os.path.join(own, uid), dirs_exist_ok=True)
    if missing:
        raise RuntimeError(f"{len(missing)} explorers have frames neither in {own} nor in {html_frames} "
                           f"(e.g. {missing[:3]}): build the html book (make book) or rebuild with --all")


def _link_pdf(app, exception) -> None:
    if exception is None and app.builder.name == "html":
        link_pdf(app.outdir, app.config.root_doc + ".html")


def setup(app) -> dict:
    """Sphinx extension hook: notebooks executed by this build render static explorers.

    Sets :data:`STATIC_ENV` and :data:`FRAMES_ENV` (``<outdir>/_explorer``, emptied first) for
    the kernels that execute the notebooks, so that the frames are files next to the pages;
    fills each explorer's path to them; makes the pages' images load lazily; drops widget
    state saved in the notebooks and the CDN stylesheet of ``to_jshtml`` animations from the pages;
    lets the single-page builder use the html builder's node visitors
    (:func:`_singlehtml_uses_html_handlers`) and the html build's frames
    (:func:`_frames_of_html_build`); serves the theme's icons from CSS (:func:`_light_icons`);
    links the front page to the PDF only when it exists (:func:`link_pdf`).
    """
    import shutil

    os.environ[STATIC_ENV] = "1"
    outdir = getattr(app, "outdir", None)
    if outdir is not None:
        target = frames_dir(outdir)
        shutil.rmtree(target, ignore_errors=True)
        os.makedirs(target, exist_ok=True)
        os.environ[FRAMES_ENV] = target
    app.connect("source-read", _drop_saved_widget_state)
    app.connect("doctree-read", _drop_cdn_links)
    app.connect("doctree-resolved", _fill_base)
    app.connect("html-page-context", _lazy_images)
    app.connect("builder-inited", _singlehtml_uses_html_handlers)
    app.connect("build-finished", _light_icons)
    app.connect("build-finished", _frames_of_html_build)
    app.connect("build-finished", _link_pdf)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
