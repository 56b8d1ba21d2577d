"""Matplotlib panels shared by every figure of the book.

Each function draws on an ``Axes`` it is given and returns it, so a figure function
composes panels freely. Nothing here simulates: pass a :class:`~pputils.SimulationResult`.
"""
from __future__ import annotations

import contextlib
import contextvars
import inspect
import math
import os
import re
from types import MappingProxyType

import matplotlib.pyplot as plt
import numpy as np

from ..simulation import SimulationResult

__all__ = ["LABELS", "STYLE", "new_figure", "plot_coords", "plot_inputs", "plot_path", "plot_bound", "plot_barrier",
           "draw_unicycle", "table", "summary", "provenance", "panel", "plot_lyapunov", "same_ylim", "unit_label",
           "unitless", "robust_ylim", "zoom_inset", "oscillates_near_goal", "place_legends", "fixed_legends", "legend_overlap",
           "show_crossings", "simulate_to_crossing", "stop_info", "mark_end", "reference_line"]

#: axis labels of the coordinates (mathtext)
LABELS = {
    "r": r"$r$ [m]", "gamma": r"$\gamma$ [rad]", "delta": r"$\delta$ [rad]",
    "e1": r"$e_1$ [m]", "e2": r"$e_2$ [m]", "e3": r"$e_3$ [rad]",
    "ex": r"$x - x_d$ [m]", "ey": r"$y - y_d$ [m]", "x": r"$x$ [m]", "y": r"$y$ [m]", "theta": r"$\theta$ [rad]",
    "v": r"$v$ [m/s]", "omega": r"$\omega$ [rad/s]", "xd": r"$x_d$ [m]", "vd": r"$v_d$ [m/s]",
}

#: colour cycle used for coordinates so that r / gamma / delta keep their colours across figures
COLORS = {"r": "C0", "gamma": "C1", "delta": "C2", "e1": "C0", "e2": "C1", "e3": "C2",
          "x": "C0", "y": "C1", "theta": "C2", "ex": "C0", "ey": "C1", "v": "C3", "omega": "C4"}

#: Type sizes of the book's figures (points). A full-width figure of ``width`` inches is shown
#: about ``DISPLAY_PX`` CSS pixels wide on the site, so a size s shows as s/72 * DISPLAY_PX/width px;
#: ``tests/test_figure_readability.py`` checks every registered figure against ``MIN_FONT_PX``.
STYLE = {
    "font.size": 11.0, "axes.titlesize": 11.5, "axes.labelsize": 11.0, "xtick.labelsize": 10.5,
    "ytick.labelsize": 10.5, "legend.fontsize": 10.5, "figure.titlesize": 12.0, "lines.linewidth": 1.6,
    "legend.framealpha": 0.9, "legend.borderaxespad": 0.3,
    "legend.handlelength": 1.6, "legend.columnspacing": 1.0,
}
#: width (CSS px) at which the site shows a full-width figure: the sphinx-book-theme content
#: column, measured in Chromium at a 1280 px window (672 px)
DISPLAY_PX = 672
#: smallest type on a figure at that width (CSS px)
MIN_FONT_PX = 9.0
#: a figure is never shown wider than its own pixels; the notebooks draw at 90 dpi
NOTEBOOK_DPI = 90



def frozen(res: SimulationResult) -> SimulationResult:
    """``res`` made read-only and returned: the figure modules cache their runs, so an exercise
    that writes into one (``res.x[0] = 5``) raises instead of altering later figures."""
    arrays = [getattr(res, n) for n in ("t", "x", "y", "theta", "v", "omega", "V", "Vdot_claim")]
    arrays += [*res.coords.values(), *res.perf.values(), *(a for pair in res.bounds.values() for a in pair)]
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.flags.writeable = False
    for name in ("params", "coords", "perf", "bounds", "extra"):
        if not isinstance(res.__dict__[name], MappingProxyType):
            object.__setattr__(res, name, MappingProxyType(res.__dict__[name]))
    return res

def apply_style() -> None:
    """Set the book's type sizes (:data:`STYLE`) in matplotlib's rcParams (done on import)."""
    import matplotlib
    matplotlib.rcParams.update(STYLE)


apply_style()


def display_scale(fig) -> float:
    """CSS px per point of ``fig`` on the site: shown at min(its width at 90 dpi, DISPLAY_PX)."""
    width_in = float(fig.get_size_inches()[0])
    return min(width_in * NOTEBOOK_DPI, DISPLAY_PX) / width_in / 72.0


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 9.0, height: float = 3.0, squeeze: bool = True,
               **kw):
    """A figure and its axes, sized for the book: ``width`` in inches, ``height`` per row.

    As ``plt.subplots``: ``new_figure(1, 3)`` gives a 1-D array of three axes (``axs[0]``),
    ``new_figure(2, 2)`` a 2-D one, ``new_figure()`` one ``Axes``; ``squeeze=False`` always a 2-D array.

    >>> fig, axs = new_figure(1, 3)
    >>> axs.shape
    (3,)
    """
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height * nrows), squeeze=squeeze,
                             layout="constrained", **kw)
    return fig, axes


def _series(res: SimulationResult, name: str) -> np.ndarray:
    if name in ("x", "y", "theta", "v", "omega"):
        return getattr(res, name)
    if name.endswith((":lo", ":hi")):   # a performance bound of a coordinate
        return res.bounds[name[:-3]][name.endswith(":hi")]
    return res.coords[name]


# --------------------------------------------------------------------------- labels and units

def unit_label(names) -> str:
    """A y label naming every quantity of a panel with its unit, grouped by unit.

    ``["r", "gamma", "delta"]`` gives ``$r$ [m], $\\gamma$, $\\delta$ [rad]``: metres and
    radians on one axis are never mixed silently.
    """
    groups: dict[str, list[str]] = {}
    for n in names:
        text = LABELS.get(n, n)
        sym, _, unit = text.partition(" [")
        groups.setdefault(unit.rstrip("]") if unit else "", []).append(sym)
    return ", ".join(", ".join(syms) + (f" [{u}]" if u else "") for u, syms in groups.items())


def unitless(ax, label: str | None = None):
    """Declare the y quantity of ``ax`` dimensionless (the readability check accepts it without a unit)."""
    if label is not None:
        ax.set_ylabel(label)
    ax.pputils_unitless = True
    return ax


def reference_line(ax, y: float = 0.0, **kw):
    """A thin horizontal guide (not data: legends may sit on it)."""
    line = ax.axhline(y, color=kw.pop("color", "0.6"), lw=kw.pop("lw", 0.6), **kw)
    line.set_gid("pp-guide")
    return line


# --------------------------------------------------------------------------- scale robust to one spike

#: quantiles of the samples that set a time panel's y range when one spike would flatten the rest
ROBUST_Q = (0.02, 0.98)
#: the range is clipped when the full range is this many times wider than the robust one
SPIKE_RATIO = 3.0


def robust_ylim(ax, lines=None, *, unit: str | None = None):
    """One rule for every time panel: clip a spike and say so.

    The y range is that of the samples between the quantiles :data:`ROBUST_Q` of every
    curve (padded by 15 %). When the full range is more than :data:`SPIKE_RATIO` times
    wider, the axis is clipped to the robust range and each clipped peak gets a marker on
    the axis edge and its value in a row of notes above the panel ("$v$ peak 35.2",
    :func:`_clip_marks`); otherwise the full range is kept. Returns the list of clipped
    ``(line, t, value)``.
    """
    _unmark(ax)
    lines = _curves(ax, lines)
    if not lines:
        return []
    ys = [np.asarray(ln.get_ydata(), float) for ln in lines]
    allv = np.concatenate([y[np.isfinite(y)] for y in ys]) if ys else np.array([])
    if allv.size == 0:
        return []
    lo, hi = float(allv.min()), float(allv.max())
    qlo = min(float(np.quantile(y[np.isfinite(y)], ROBUST_Q[0])) for y in ys if np.isfinite(y).any())
    qhi = max(float(np.quantile(y[np.isfinite(y)], ROBUST_Q[1])) for y in ys if np.isfinite(y).any())
    qlo, qhi = min(qlo, 0.0) if lo <= 0 <= hi else qlo, max(qhi, 0.0) if lo <= 0 <= hi else qhi
    span = max(qhi - qlo, 1e-9)
    if hi - lo <= SPIKE_RATIO * span:
        return []
    ax.set_ylim(qlo - 0.15 * span, qhi + 0.15 * span)
    return mark_clipped(ax, lines, unit)


def _unmark(ax) -> None:
    for old in getattr(ax, "_pp_clip_artists", []):
        old.remove()
    ax._pp_clip_artists = []
    _title_pad(ax, 0.0)


def _curves(ax, lines=None) -> list:   # the data curves of a time panel (no marks, guides, ends)
    return [ln for ln in (lines if lines is not None else ax.get_lines()) if ln.get_gid() not in ("pp-guide", "pp-clip",
            "pp-stop", "pp-stopline") and len(np.atleast_1d(ln.get_ydata())) > 2]


def mark_clipped(ax, lines=None, unit: str | None = None) -> list:
    """Mark the peaks of ``lines`` (default: the panel's curves) outside the y view of ``ax``
    (:func:`_clip_marks`); returns them as ``(line, t, value)``. A live explorer's held view
    (:func:`draw_live`) is marked again."""
    _unmark(ax)
    bottom, top = ax.get_ylim()
    clipped = []
    for ln, y in ((ln, np.asarray(ln.get_ydata(), float)) for ln in _curves(ax, lines)):
        x = np.asarray(ln.get_xdata(), float)
        for edge, pick, top_edge in ((top, np.nanargmax, True), (bottom, np.nanargmin, False)):
            i = int(pick(y))
            if (y[i] > top) if top_edge else (y[i] < bottom):
                clipped.append((ln, float(x[i]), float(y[i])))
    ax.pputils_clipped = clipped
    _clip_marks(ax, [c for c in clipped if not _is_bound_line(c[0])], top, unit)
    return clipped


def _is_bound_line(ln) -> bool:
    return ":" in str(getattr(ln, "pputils_name", ""))   # "e3:hi": a bound drawn by plot_coords


_STYLE_NAMES = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dash-dot"}


def _clip_marks(ax, clipped, top: float, unit: str | None) -> None:
    """A marker on the axis edge where each clipped curve leaves the panel, and its value in a row of
    notes above the panel (off the data; wrapped to the panel's width, the title moved above them).

    Markers of one edge closer than a marker's width are set side by side (none hides another);
    the notes of one curve label are merged ("$e_3$ min -0.52 (solid), -0.97 (dashed)"), and a
    bound's own clipped start (its value is a setting) gets no mark.
    """
    from matplotlib.transforms import offset_copy

    if not clipped:
        return
    x0, x1 = ax.get_xlim()
    near = 0.03 * abs(x1 - x0)
    placed: list = []
    for ln, x, y in clipped:
        up = y > top
        k = sum(1 for (u, px) in placed if u == up and abs(px - x) < near)
        placed.append((up, x))
        trans = offset_copy(ax.transData, fig=ax.figure, x=8.0 * k, units="points")
        mark, = ax.plot([x], [ax.get_ylim()[1 if up else 0]], marker="^" if up else "v", ms=7, color=ln.get_color(),
                        clip_on=False, ls="none", zorder=6, gid="pp-clip", transform=trans)
        ax._pp_clip_artists.append(mark)
    styles = {ln.get_linestyle() for ln, _, _ in clipped}
    groups: dict = {}
    for ln, _, y in clipped:
        label = ln.get_label() if not ln.get_label().startswith("_") else ""
        key = (label, y > top, ln.get_color())
        groups.setdefault(key, {}).setdefault(f"{y:.3g}", _STYLE_NAMES.get(ln.get_linestyle(), "other"))
    renderer = ax.figure.canvas.get_renderer()
    scale = 72.0 / ax.figure.dpi
    width = 0.9 * ax.get_window_extent(renderer).width * scale   # the panel's width, points (layout shrinks it a little)
    x = row = 0.0
    height = 0.0
    for (label, up, color), values in groups.items():   # values: text -> line style
        shown = [v + (f" ({st})" if len(styles) > 1 and len(values) > 1 else "") for v, st in values.items()]
        text = f"{label} {'peak' if up else 'min'} " + ", ".join(shown) + (f" {unit}" if unit else "")
        note = ax.annotate(text.strip(), (0.0, 1.0), xycoords="axes fraction", xytext=(x, 5.0), textcoords="offset points",
                           ha="left", va="bottom", fontsize=SMALL_PT, color=color, annotation_clip=False, zorder=7,
                           gid="pp-clipnote")
        ext = note.get_window_extent(renderer)
        w, height = ext.width * scale, ext.height * scale
        if x > 0 and x + w > width:   # wrap: a new row above
            x, row = 0.0, row + 1
        note.set_position((x, 5.0 + row * (height + 1.0)))
        x += w + 8.0
        ax._pp_clip_artists.append(note)
    _title_pad(ax, (row + 1) * (height + 1.0) + 2.0)


def _title_pad(ax, extra: float) -> None:
    """The titles of ``ax`` ``extra`` points higher than matplotlib puts them (above the notes of
    :func:`_clip_marks`)."""
    if extra or getattr(ax, "_pp_title_raised", False):
        ax._set_title_offset_trans(float(plt.rcParams["axes.titlepad"]) + extra)
        ax._pp_title_raised = bool(extra)


# --------------------------------------------------------------------------- where a run stopped

def stop_info(res) -> dict | None:
    """How a run ended early: ``{"kind": "violated"|"goal"|"singular"|"error", "t": ..., "text": ...}``.

    ``None`` for a run that reached ``t_final``. A run cut at a bound crossing carries its
    crossing in ``res.extra["violation"]`` (see :func:`simulate_to_crossing`) or has status
    ``"violated"``.
    """
    extra = getattr(res, "extra", {}) or {}
    status = getattr(res, "status", "t_final")
    viol = extra.get("violation")
    if viol is not None or status == "violated":
        viol = viol or {"t": float(res.t[-1]), "coordinate": "", "message": getattr(res, "message", "")}
        name = viol.get("coordinate", "")
        sym = LABELS.get(name, name).split(" [")[0] if name else "a coordinate"
        return {"kind": "violated", "t": float(viol["t"]), "coordinate": name,
                "text": f"{sym} reached its bound at t = {float(viol['t']):.3g} s: run stopped"}
    if status in ("goal", "singular"):
        return {"kind": status, "t": float(res.t[-1]),
                "text": ("at rest at the goal" if status == "goal" else "stopped (r = 0)") + f", t = {res.t[-1]:.3g} s"}
    return None


def mark_end(ax, res, x, y, color, *, time_axis: bool = True):
    """A marker where a curve of ``res`` ends early: red cross at a bound crossing, dot otherwise."""
    info = stop_info(res)
    if info is None or len(x) == 0:
        return None
    if info["kind"] == "violated":
        ax.plot([x[-1]], [y[-1]], marker="X", ms=9, color="#c00000", mec="white", mew=0.8, ls="none", zorder=8,
                gid="pp-stop")
        if time_axis and not getattr(ax, "_pp_stop_line", False):
            ax.axvline(info["t"], color="#c00000", lw=0.9, ls=":", gid="pp-stopline")
            ax._pp_stop_line = True
    else:
        ax.plot([x[-1]], [y[-1]], marker="o", ms=5, color=color, mec="white", mew=0.6, ls="none", zorder=7,
                gid="pp-stop")
    return info


def _time_axis(ax, res_t, robust: bool = False):
    """Time panels end where the data end: no margin before 0 or after the last sample.

    ``robust=True`` marks a panel whose y range :func:`finish` sets by :func:`robust_ylim`.
    """
    ax.margins(x=0.0)
    ax.set_xlabel("t [s]")
    if robust:
        ax.pputils_robust = True


# --------------------------------------------------------------------------- panels

def plot_coords(ax, res: SimulationResult, names=None, *, title: str | None = None, style: str = "-",
                label_suffix: str = ""):
    """The law's coordinates over time (default: r, gamma, delta or e1, e2, e3); a coordinate the
    law bounds is drawn with its performance bounds (thin dash-dot lines of its colour)."""
    if names is None:
        names = [n for n in ("r", "gamma", "delta", "e1", "e2", "e3", "ex", "ey") if n in res.coords]
    lines = []
    for n in names:
        data = _series(res, n)
        sym = LABELS.get(n, n).split(" [")[0]
        ln, = ax.plot(res.t, data, style, color=COLORS.get(n), label=sym + label_suffix)
        ln.pputils_name, ln.pputils_law = n, res.law
        lines.append(ln)
        mark_end(ax, res, res.t, data, ln.get_color())
        for side in ("hi", "lo") if n in res.bounds else ():
            b, = ax.plot(res.t, _series(res, f"{n}:{side}"), "-.", lw=0.9, color=ln.get_color(),
                         label=f"bounds of {sym}" if side == "hi" else "_nolegend_")
            b.pputils_name = f"{n}:{side}"
    ax.pputils_names = list(dict.fromkeys([*getattr(ax, "pputils_names", []), *names]))
    ax.set_ylabel(unit_label(ax.pputils_names))
    if not any(ln.get_gid() == "pp-guide" for ln in ax.get_lines()):
        reference_line(ax)
    _time_axis(ax, res.t, robust=True)
    ax.legend(loc="best")
    ax.set_title(title if title is not None else "coordinates")
    return ax


def plot_inputs(ax, res: SimulationResult, *, title: str | None = None, style: str = "-", label_suffix: str = ""):
    """Driving velocity v and steering velocity omega over time."""
    for name in ("v", "omega"):
        data = getattr(res, name)
        ln, = ax.plot(res.t, data, style, color=COLORS[name], label=LABELS[name].split(" [")[0] + label_suffix)
        ln.pputils_name = name
        mark_end(ax, res, res.t, data, ln.get_color())
    ax.set_ylabel(unit_label(["v", "omega"]))
    if not any(ln.get_gid() == "pp-guide" for ln in ax.get_lines()):
        reference_line(ax)
    _time_axis(ax, res.t, robust=True)
    ax.legend(loc="best")
    ax.set_title(title if title is not None else "inputs")
    return ax


def draw_unicycle(ax, x: float, y: float, theta: float, *, size: float = 0.12, color: str = "k", alpha: float = 1.0):
    """A small triangle at (x, y) pointing along theta."""
    c, s = np.cos(theta), np.sin(theta)
    pts = np.array([[1.0, 0.0], [-0.6, 0.5], [-0.6, -0.5], [1.0, 0.0]]) * size
    rot = pts @ np.array([[c, s], [-s, c]])
    ax.fill(x + rot[:, 0], y + rot[:, 1], color=color, alpha=alpha, lw=0)
    return ax


def _pose_indices(x, y, n_poses: int, min_gap: float, goal) -> list[int]:
    """Up to ``n_poses`` samples equally spaced along the path, none closer than ``min_gap``
    to another or to the goal (no pile-up of arrows where the path zig-zags)."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    if s[-1] <= 0:
        return [0]
    keep: list[int] = []
    for i in np.searchsorted(s, np.linspace(0.0, s[-1], max(n_poses, 1))).clip(0, len(s) - 1):
        i = int(i)
        if keep and min(math.hypot(x[i] - x[k], y[i] - y[k]) for k in keep) < min_gap:
            continue
        if keep and math.hypot(x[i] - goal[0], y[i] - goal[1]) < min_gap:
            continue
        keep.append(i)
    return keep


#: a path "oscillates near the goal" when its length within ZOOM_RADIUS * extent of the goal
#: is more than ZOOM_LENGTH times that radius
ZOOM_RADIUS, ZOOM_LENGTH = 0.15, 3.0


def oscillates_near_goal(res: SimulationResult) -> bool:
    """Whether the path zig-zags near the goal enough to deserve a zoom (see :data:`ZOOM_RADIUS`)."""
    gx, gy = res.goal[0], res.goal[1]
    span = max(float(np.ptp(res.x)), float(np.ptp(res.y)), 1e-9)
    radius = ZOOM_RADIUS * span
    d = np.hypot(res.x - gx, res.y - gy)
    seg = np.hypot(np.diff(res.x), np.diff(res.y))
    inside = (d[1:] < radius) & (d[:-1] < radius)
    return bool(seg[inside].sum() > ZOOM_LENGTH * radius)


def _path_limits(ax, xs, ys, pad: float = 0.08):
    x0, x1 = float(np.min(xs)), float(np.max(xs))
    y0, y1 = float(np.min(ys)), float(np.max(ys))
    span = max(x1 - x0, y1 - y0, 0.2)
    px, py = pad * span, pad * span
    ax.set_xlim(x0 - px, x1 + px)
    ax.set_ylim(y0 - py, y1 + py)


def plot_path(ax, res: SimulationResult, *, title: str | None = None, n_poses: int = 6, color: str = "C0",
              label: str | None = None, style: str = "-", zoom: bool | None = None):
    """The path in the plane with a few poses drawn along it, the start and the goal.

    Equal aspect with the axes box fitted to the data (no empty margins inside the axes).
    ``zoom`` (default: when the run oscillates near the goal) adds an inset around the goal.
    Several runs may be drawn on one axes; limits cover all of them.
    """
    path, = ax.plot(res.x, res.y, style, color=color, label=label)
    path.pputils_name = "path"
    span = max(float(np.ptp(res.x)), float(np.ptp(res.y)), 0.5)
    gx, gy, gth = res.goal
    for i in _pose_indices(res.x, res.y, n_poses, 0.12 * span, (gx, gy)):
        draw_unicycle(ax, res.x[i], res.y[i], res.theta[i], size=0.05 * span, color=color, alpha=0.6)
    handles = {t.get_label() for t in ax.get_lines()}
    if "goal" not in handles:
        ax.plot([gx], [gy], marker="*", ms=13, color="k", ls="none", label="goal", zorder=5)
    if "start" not in handles:
        ax.plot([res.x[0]], [res.y[0]], marker="o", ms=6, color="0.3", ls="none", label="start", zorder=5)
    mark_end(ax, res, res.x, res.y, color, time_axis=False)
    xs = np.concatenate([*(np.asarray(ln.get_xdata(), float) for ln in ax.get_lines())])
    ys = np.concatenate([*(np.asarray(ln.get_ydata(), float) for ln in ax.get_lines())])
    _path_limits(ax, xs, ys)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"$x$ [m]")
    ax.set_ylabel(r"$y$ [m]")
    ax.legend(loc="best")
    ax.set_title(title if title is not None else "path")
    runs = [*getattr(ax, "pputils_runs", []), (res, color, style)]
    ax.pputils_runs = runs
    if zoom if zoom is not None else oscillates_near_goal(res):
        ax.pputils_zoom = True       # drawn by finish(), once every run is on the axes
    return ax


def zoom_inset(ax, size: float = 0.4, target=None):
    """A view of a path panel ``ax`` around the goal, drawn from every run on it (``ax.pputils_runs``).

    In ``target`` (an axes of its own, e.g. panel (f)) when given; otherwise in an inset in
    the corner of ``ax`` that holds no start of a path, then not the goal, then the fewest path points. The zoomed square is outlined on ``ax``.
    """
    runs = ax.pputils_runs
    res0 = runs[0][0]
    gx, gy = res0.goal[0], res0.goal[1]
    span = max(max(float(np.ptp(r.x)), float(np.ptp(r.y))) for r, _, _ in runs)
    radius = ZOOM_RADIUS * span
    if target is None:
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        fx = np.concatenate([(r.x - x0) / (x1 - x0) for r, _, _ in runs])
        fy = np.concatenate([(r.y - y0) / (y1 - y0) for r, _, _ in runs])
        gfx, gfy = (gx - x0) / (x1 - x0), (gy - y0) / (y1 - y0)
        starts = [((r.x[0] - x0) / (x1 - x0), (r.y[0] - y0) / (y1 - y0)) for r, _, _ in runs]
        best = None
        for cx, cy in ((1 - size, 1 - size), (0.0, 1 - size), (1 - size, 0.0), (0.0, 0.0)):
            m = 0.03
            def within(px, py):
                return cx - m < px < cx + size + m and cy - m < py < cy + size + m
            inside = int(((fx > cx - m) & (fx < cx + size + m) & (fy > cy - m) & (fy < cy + size + m)).sum())
            key = (any(within(*st) for st in starts), within(gfx, gfy), inside)   # never on a start
            if best is None or key < best[0]:
                best = (key, (cx, cy))
        cx, cy = best[1]
        target = ax.inset_axes([cx + 0.015, cy + 0.015, size - 0.03, size - 0.03])
        target.set_xticks([])
        target.set_yticks([])
        target.pputils_inset_of = ax
        ax.pputils_inset = target
        small = True
    else:
        small = False
    for r, color, style in runs:
        near = np.hypot(r.x - gx, r.y - gy) < 1.3 * radius
        target.plot(np.where(near, r.x, np.nan), np.where(near, r.y, np.nan), style, color=color,
                    lw=1.2 if small else None)
        mark_end(target, r, r.x, r.y, color, time_axis=False)
    target.plot([gx], [gy], marker="*", ms=10 if small else 13, color="k", ls="none", zorder=5)
    target.set_xlim(gx - radius, gx + radius)
    target.set_ylim(gy - radius, gy + radius)
    target.set_aspect("equal", adjustable="box")
    if not small:
        target.set_xlabel(r"$x$ [m]")
        target.set_ylabel(r"$y$ [m]")
    else:
        target.text(0.03, 0.97, f"goal ±{radius:.2g} m", transform=target.transAxes, ha="left", va="top",
                    fontsize=SMALL_PT, color="0.25")
    from matplotlib.patches import Rectangle
    ax.add_patch(Rectangle((gx - radius, gy - radius), 2 * radius, 2 * radius, fill=False, ec="0.35", lw=0.8,
                           ls="--", gid="pp-guide"))
    return target


def plot_bound(ax, res: SimulationResult, name: str, *, title: str | None = None):
    """One bounded coordinate with its lower and upper performance bounds (shaded outside, to the axis ends)."""
    lo, hi = res.bounds[name]
    c = res.coords[name]
    ln, = ax.plot(res.t, c, color=COLORS.get(name, "C0"), label=LABELS.get(name, name).split(" [")[0])
    ax.plot(res.t, hi, "k--", lw=1.0, label="bounds")
    ax.plot(res.t, lo, "k--", lw=1.0)
    top = max(float(np.max(hi)), float(np.max(c))) * 1.1 + 1e-9
    bottom = min(float(np.min(lo)), float(np.min(c))) * 1.1 - 1e-9
    ax.fill_between(res.t, hi, top, color="0.85", lw=0, gid="pp-shade")
    ax.fill_between(res.t, bottom, lo, color="0.85", lw=0, gid="pp-shade")
    ax.set_ylim(bottom, top)
    mark_end(ax, res, res.t, c, ln.get_color())
    _time_axis(ax, res.t)
    ax.set_ylabel(LABELS.get(name, name))
    ax.legend(loc="best")
    ax.set_title(title if title is not None else f"{name} inside its bounds")
    return ax


def plot_barrier(ax, res: SimulationResult, name: str, *, title: str | None = None, label: str | None = None,
                 color: str | None = None):
    """The barrier term -ln cos(c/rho) of a log-cos bound over time (Figs 3.9a, 3.11a, 4.15)."""
    lo, hi = res.bounds[name]
    chat = res.coords[name] / (hi / (np.pi / 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        b = -np.log(np.cos(chat))
    ln, = ax.plot(res.t, b, label=label, color=color)
    mark_end(ax, res, res.t, b, ln.get_color())
    _time_axis(ax, res.t)
    sym = LABELS.get(name, name)[1:].split('$')[0]
    unitless(ax, rf"$-\ln\cos\hat{{{sym}}}$")
    ax.set_title(title or rf"$-\ln\cos\hat{{{sym}}}$")
    return ax


# --------------------------------------------------------------------------- runs cut at a bound crossing

_SHOW_CROSSINGS = contextvars.ContextVar("pputils_show_crossings", default=False)


@contextlib.contextmanager
def show_crossings(on: bool = True):
    """Within the block, figure functions draw a run that crosses a bound up to the crossing
    (marked) instead of raising :class:`~pputils.simulation.BoundViolation` (explorers use this)."""
    token = _SHOW_CROSSINGS.set(on)
    try:
        yield
    finally:
        _SHOW_CROSSINGS.reset(token)


_FIXED_LEGENDS = contextvars.ContextVar("pputils_fixed_legends", default=None)


@contextlib.contextmanager
def fixed_legends(outside: "tuple[bool, ...] | None"):
    """Within the block, :func:`place_legends` draws nothing: the legend of the i-th axes
    that has one goes outside if ``outside[i]``, else stays where matplotlib puts it
    (``None``: the usual check). The explorers' frames reuse the choice of their first frame."""
    token = _FIXED_LEGENDS.set(outside)
    try:
        yield
    finally:
        _FIXED_LEGENDS.reset(token)


def _outside(fig) -> tuple[bool, ...]:
    return tuple(bool(getattr(ax.get_legend(), "_pp_outside", False)) for ax in fig.axes if ax.get_legend() is not None)


def crossings_shown() -> bool:
    """Whether :func:`show_crossings` is on."""
    return _SHOW_CROSSINGS.get()


def simulate_to_crossing(simulate, law, q0, **kw) -> SimulationResult:
    """``simulate(law, q0, **kw)``; a run that crosses a bound is returned up to the crossing.

    Uses ``simulate(..., on_violation="return")`` where :func:`pputils.simulate` has it;
    otherwise catches :class:`~pputils.simulation.BoundViolation` and takes its ``result``,
    or simulates again to just before the crossing time. The result's
    ``extra["violation"]`` holds ``{"t", "coordinate", "message"}``.
    """
    from ..simulation import BoundViolation

    try:
        accepts = "on_violation" in inspect.signature(simulate).parameters
    except (TypeError, ValueError):
        accepts = False
    if accepts:
        res = simulate(law, q0, on_violation="return", **kw)
        if getattr(res, "status", "") == "violated" and "violation" not in res.extra:
            exc = res.extra.get("exception")
            res.extra["violation"] = {"t": float(getattr(exc, "t", res.t[-1])),
                                      "coordinate": getattr(exc, "coordinate", ""), "message": res.message}
        return res
    try:
        return simulate(law, q0, **kw)
    except BoundViolation as exc:
        res = getattr(exc, "result", None)
        if res is None:
            t_cut = float(exc.t) * (1.0 - 1e-6)
            if not t_cut > 0:
                raise
            res = simulate(law, q0, **{**kw, "t_final": t_cut})
        res.extra["violation"] = {"t": float(exc.t), "coordinate": getattr(exc, "coordinate", ""), "message": str(exc)}
        return res


def crossing_note(fig, *results) -> None:
    """A red line at the top of ``fig`` naming each run that stopped at a bound crossing."""
    notes = [i["text"] for r in results if (i := stop_info(r)) and i["kind"] == "violated"]
    if notes:
        fig.suptitle("; ".join(dict.fromkeys(notes)), color="#c00000", fontsize="medium")


def table(rows: list[dict], columns: list[str]) -> str:
    """Fixed-width text table (deterministic, for printed cells that nbval checks).

    The result is a :class:`pputils.figures.tables.Table`: a ``str`` that also renders as an
    HTML table when it is the value of a notebook cell (instead of being printed).
    """
    from .tables import Table
    return Table.from_rows(rows, columns)


def _fmt(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def provenance_text(*results: SimulationResult) -> str:
    """One line naming the pputils version, the law(s) and the parameters behind a figure."""
    from .. import __version__
    parts = []
    for res in results:
        params = ", ".join(f"{k}={_fmt(v)}" for k, v in res.params.items() if k not in ("sx", "sy"))
        ref = f" ({res.reference})" if res.reference else ""
        q0 = ", ".join(_fmt(float(q)) for q in res.q0)
        parts.append(f"law {res.law}{ref}: q0=({q0}); {params}")
    return f"pputils {__version__} | " + " | ".join(parts)


#: type size of the provenance line (points); the readability check holds it to MIN_FONT_PX too
PROVENANCE_PT = 9.7
#: smallest type on a figure (points): notes on clipped peaks, inset labels
SMALL_PT = 9.7


def provenance(fig, *results: SimulationResult, fontsize: float | None = None, note: str | None = None):
    """Write the provenance line under the figure (and keep it in ``fig.pputils_provenance``).

    ``note`` describes what is behind a figure that has no simulation (a diagram, a
    plotted formula); it is appended to (or, without results, replaces) the law list.
    Also finishes the figure: legends moved off the data (:func:`place_legends`) and a red
    note naming a run that stopped at a bound crossing.
    """
    if results:
        text = provenance_text(*results) + (f" | {note}" if note else "")
    else:
        from .. import __version__
        text = f"pputils {__version__} | {note or 'no simulation'}"
    provenance_line(fig, text, fontsize)
    return finish(fig, *results)


def finish(fig, *results):
    """Last step of every figure: spike-robust y ranges, crossing note, legends off the data."""
    for ax in list(fig.axes):
        if getattr(ax, "pputils_robust", False):
            robust_ylim(ax, unit=None)
        if getattr(ax, "pputils_zoom", False) and getattr(ax, "pputils_inset", None) is None:
            zoom_inset(ax)
    if results:
        crossing_note(fig, *results)
    place_legends(fig)
    return fig


def provenance_line(fig, text: str, fontsize: float | None = None):
    """The provenance ``text`` under ``fig``, wrapped to the figure's width, legible on the site."""
    import textwrap

    size = PROVENANCE_PT if fontsize is None else fontsize
    chars = max(40, int(fig.get_size_inches()[0] * 72 / (0.52 * size)))
    fig.pputils_provenance = text
    fig.text(0.5, 0.0, "\n".join(textwrap.wrap(text, chars)), ha="center", va="top", fontsize=size, color="0.3",
             gid="pp-provenance")
    return fig


# --------------------------------------------------------------------------- legends off the data

def legend_overlap(ax, legend=None, pad: float = 1.0) -> int:
    """How many data points or segment crossings of ``ax`` lie under its legend (display coords).

    0 means the legend covers no curve, marker or shaded bound. Needs a drawn figure
    (``fig.draw_without_rendering()``). Segments are tested, not just vertices (:func:`covered`).
    """
    legend = legend or ax.get_legend()
    if legend is None or not legend.get_visible():
        return 0
    return covered(ax, legend.get_window_extent(), pad)


def covered(ax, box, pad: float = 1.0) -> int:
    """How many data points or segment crossings of ``ax`` lie under the display box ``box``
    (the part of it inside the axes, shrunk by ``pad`` px): 0 means it covers no curve, marker
    or shaded bound of ``ax``. Needs a drawn figure."""
    from matplotlib.path import Path
    from matplotlib.transforms import Bbox

    axbox = ax.get_window_extent()
    x0, y0 = max(box.x0, axbox.x0) + pad, max(box.y0, axbox.y0) + pad
    x1, y1 = min(box.x1, axbox.x1) - pad, min(box.y1, axbox.y1) - pad
    if x0 >= x1 or y0 >= y1:
        return 0
    region = Bbox([[x0, y0], [x1, y1]])
    hits = 0
    for ln in ax.get_lines():
        if ln.get_gid() in ("pp-guide", "pp-stopline") or not ln.get_visible():
            continue
        xy = np.column_stack([np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float)])
        xy = xy[np.isfinite(xy).all(axis=1)]
        if not len(xy):
            continue
        disp = ax.transData.transform(xy)
        if ln.get_linestyle() in ("None", "none", "") or len(disp) == 1:
            hits += int(((disp[:, 0] > x0) & (disp[:, 0] < x1) & (disp[:, 1] > y0) & (disp[:, 1] < y1)).sum())
        elif Path(disp).intersects_bbox(region, filled=False):
            hits += 1
    for artist in [*ax.patches, *ax.collections]:
        if not artist.get_visible() or artist.get_gid() in ("pp-shade", "pp-guide"):
            continue
        try:
            ext = artist.get_window_extent()
        except Exception:  # pragma: no cover - artists without an extent
            continue
        if ext.width <= 0 or ext.height <= 0:
            continue
        paths = artist.get_paths() if hasattr(artist, "get_paths") else [artist.get_path()]
        trans = artist.get_transform()
        for path in paths:
            if len(path.vertices) and path.transformed(trans).intersects_bbox(region, filled=True):
                hits += 1
                break
    inset = getattr(ax, "pputils_inset", None)
    if inset is not None and inset.get_window_extent().overlaps(region):
        hits += 1
    return hits


def place_legends(fig) -> None:
    """Keep every legend off the data: try matplotlib's best spot, verify, else move it outside.

    The figure is laid out once (no pixels); a legend whose box covers data
    (:func:`legend_overlap`) goes outside its axes, to the right, and the check is repeated
    after the new layout. Legends already outside stay where they are.
    """
    axes = [ax for ax in fig.axes if ax.get_legend() is not None]
    if not axes:
        return
    fixed = _FIXED_LEGENDS.get()
    if fixed is not None:
        for ax, out in zip(axes, fixed):
            if out and not getattr(ax.get_legend(), "_pp_outside", False):
                _legend_outside(ax, ax.get_legend())
        return
    for _ in range(3):
        fig.draw_without_rendering()
        moved = False
        for ax in axes:
            leg = ax.get_legend()
            if getattr(leg, "_pp_outside", False) or legend_overlap(ax, leg) == 0:
                continue
            _legend_outside(ax, leg)
            moved = True
        if not moved:
            return


def _legend_outside(ax, leg):
    handles, labels = leg.legend_handles, [t.get_text() for t in leg.get_texts()]
    new = ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                    fontsize=leg._fontsize)
    new._pp_outside = True
    return new


def summary(*results: SimulationResult, labels: list[str] | None = None, tol: float = 0.01) -> str:
    """The small table printed under each simulated figure.

    Columns: time to the goal (pose error < ``tol``), peak ``|v|`` and ``|omega|``, and the
    smallest margin to each bound. Numbers are rounded so that the text is stable.
    """
    rows = []
    for i, res in enumerate(results):
        s = res.summary(tol)
        ttg = s["time_to_goal"]
        margins = ", ".join(f"{k} {m['margin']:.3g}" + ("" if m["respected"] else " VIOLATED")
                            for k, m in s["bounds"].items()) or "-"
        name = labels[i] if labels else res.law + (f" ({res.reference})" if res.reference else "")
        rows.append({"run": name,
                     "time to goal [s]": f"{ttg:.2f}" if ttg is not None else f"not within {s['t_end']:.0f} s" if s["t_end"] >= 10 else f"not within {s['t_end']:.2g} s",
                     "peak |v| [m/s]": f"{s['peak_abs_v']:.3g}",
                     "peak |omega| [rad/s]": f"{s['peak_abs_omega']:.3g}",
                     "smallest bound margin": margins})
    return table(rows, ["run", "time to goal [s]", "peak |v| [m/s]", "peak |omega| [rad/s]", "smallest bound margin"])


def panel(ax, letter: str, text: str):
    """Title a subplot as a lettered panel of its figure: ``(a) text``."""
    ax.set_title("")
    ax.set_title("", loc="center")
    ax.set_title(f"({letter}) {text}", loc="left")
    return ax


def plot_lyapunov(ax, *results: SimulationResult, labels: list[str] | None = None, title: str | None = None,
                  log: bool = True):
    """The Lyapunov function V(t) of each run (log scale by default), to see whether it ever increases."""
    for i, res in enumerate(results):
        label = labels[i] if labels else f"law {res.law}"
        ax.plot(res.t, res.V, label=label, color=f"C{i}")
    if log:
        ax.set_yscale("log")
    _time_axis(ax, None)
    unitless(ax, r"$V$")
    ax.legend(loc="best")
    ax.set_title(title or "Lyapunov function")
    return ax


def same_ylim(*axes):
    """Give ``axes`` a common y range (for side-by-side comparisons)."""
    lo = min(ax.get_ylim()[0] for ax in axes)
    hi = max(ax.get_ylim()[1] for ax in axes)
    for ax in axes:
        ax.set_ylim(lo, hi)
    return axes


# --------------------------------------------------------------------------- readability check

def _is_data_axes(ax) -> bool:
    return ax.axison and ax.get_visible() and getattr(ax, "pputils_inset_of", None) is None and (
        ax.get_lines() or ax.collections or ax.images)


def overlapping_texts(fig, pad: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of visible texts of a drawn ``fig`` whose boxes overlap by more than ``pad`` px: titles,
    axis labels, value notes, figure texts (tick labels and legend entries are laid out by matplotlib)."""
    from matplotlib.text import Text

    own = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            own |= {id(t) for t in [*axis.get_ticklabels(which="both"), axis.get_offset_text()]}
        if ax.get_legend() is not None:
            own |= {id(t) for t in [*ax.get_legend().get_texts(), ax.get_legend().get_title()]}
    boxes = [(t.get_text(), t.get_window_extent()) for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and id(t) not in own]
    return [(a[:30], b[:30]) for i, (a, p) in enumerate(boxes) for b, q in boxes[i + 1:] if _overlap(p, q, pad)]


def _overlap(p, q, pad: float = 1.0) -> bool:
    """Whether boxes ``p`` and ``q`` overlap by more than ``pad`` px both ways."""
    return min(p.x1, q.x1) - max(p.x0, q.x0) > pad and min(p.y1, q.y1) - max(p.y0, q.y0) > pad


def readability_problems(fig, min_px: float = MIN_FONT_PX) -> list[str]:
    """What makes ``fig`` hard to read on the site (empty list: nothing).

    * every data axes (not a diagram, not an inset) has a y label with a unit in brackets,
      or is declared dimensionless (:func:`unitless`);
    * no legend covers data (:func:`legend_overlap`), nor does a text inside a data axes
      (:func:`covered`), no clipped-peak marker hides another (:func:`robust_ylim`) and no
      inset hides the start of a path (:func:`zoom_inset`);
    * no text is smaller than ``min_px`` CSS px at the width the site shows the figure
      (:func:`display_scale`);
    * no two texts overlap (:func:`overlapping_texts`).
    """
    from matplotlib.text import Text

    fig.draw_without_rendering()
    problems = []
    for i, ax in enumerate(fig.axes):
        name = ax.get_title(loc="left") or ax.get_title() or f"axes {i}"
        if not _is_data_axes(ax):
            continue
        label = ax.get_ylabel()
        if not label:
            problems.append(f"{name}: no y label")
        elif not (re.search(r"\[[^\]]+\]", label) or getattr(ax, "pputils_unitless", False)):
            problems.append(f"{name}: y label {label!r} has no unit in brackets")
        overlap = legend_overlap(ax)
        if overlap:
            problems.append(f"{name}: legend covers data ({overlap} hits)")
        for text in ax.texts:
            hits = covered(ax, text.get_window_extent()) if text.get_visible() and text.get_text().strip() else 0
            if hits:
                problems.append(f"{name}: text {text.get_text()[:30]!r} covers data ({hits} hits)")
        marks = [ln.get_transform().transform((ln.get_xdata()[0], ln.get_ydata()[0])) for ln in ax.get_lines()
                 if ln.get_gid() == "pp-clip"]   # display positions, with their side-by-side offsets
        if any(np.hypot(*(a - b)) < 0.8 * 7 * fig.dpi / 72 for i, a in enumerate(marks) for b in marks[i + 1:]):
            problems.append(f"{name}: a clipped-peak marker hides another")
        inset = getattr(ax, "pputils_inset", None)
        if inset is not None and any(inset.get_window_extent().contains(*ax.transData.transform(xy))
                                     for ln in ax.get_lines() if ln.get_label() == "start" for xy in ln.get_xydata()):
            problems.append(f"{name}: the inset hides the start of a path")
    problems += [f"text {a!r} overlaps text {b!r}" for a, b in overlapping_texts(fig)]
    scale = display_scale(fig)
    seen = set()
    for text in fig.findobj(Text):
        if not text.get_visible() or not text.get_text().strip():
            continue
        px = text.get_fontsize() * scale
        if px < min_px - 1e-9:
            key = (text.get_text()[:30], round(px, 1))
            if key not in seen:
                seen.add(key)
                problems.append(f"text {text.get_text()[:30]!r}: {px:.1f} px < {min_px:g} px")
    return problems


# --------------------------------------------------------------------------- in-place updates (live explorers)

def _drop(ax, gids) -> None:
    for artist in [*ax.get_lines(), *ax.patches]:
        if artist.get_gid() in gids:
            artist.remove()
    ax._pp_stop_line = False


def update_time_panel(ax, res: SimulationResult) -> None:
    """Give the named curves of a time panel (``plot_coords``/``plot_inputs``) the data of ``res``, in place."""
    _drop(ax, ("pp-stop", "pp-stopline"))
    for ln in ax.get_lines():
        name = getattr(ln, "pputils_name", None)
        if name is not None:
            data = _series(res, name)
            ln.set_data(res.t, data)
            mark_end(ax, res, res.t, data, ln.get_color())
    for old in getattr(ax, "_pp_clip_artists", []):
        old.remove()
    ax._pp_clip_artists = []
    ax.relim()
    ax.autoscale_view()
    ax.set_xlim(float(res.t[0]), float(res.t[-1]))
    if getattr(ax, "pputils_robust", False):
        robust_ylim(ax)


def update_path_panel(ax, res: SimulationResult, *, n_poses: int = 6) -> None:
    """Give a one-run path panel (``plot_path``) the data of ``res``, in place."""
    _drop(ax, ("pp-stop",))
    for patch in list(ax.patches):
        patch.remove()
    color = "C0"
    for ln in ax.get_lines():
        name = getattr(ln, "pputils_name", None)
        if name == "path":
            ln.set_data(res.x, res.y)
            color = ln.get_color()
        elif ln.get_label() == "start":
            ln.set_data([res.x[0]], [res.y[0]])
        elif ln.get_label() == "goal":
            ln.set_data([res.goal[0]], [res.goal[1]])
    span = max(float(np.ptp(res.x)), float(np.ptp(res.y)), 0.5)
    for i in _pose_indices(res.x, res.y, n_poses, 0.12 * span, res.goal[:2]):
        draw_unicycle(ax, res.x[i], res.y[i], res.theta[i], size=0.05 * span, color=color, alpha=0.6)
    mark_end(ax, res, res.x, res.y, color, time_axis=False)
    xs = np.concatenate([np.asarray(ln.get_xdata(), float) for ln in ax.get_lines()])
    ys = np.concatenate([np.asarray(ln.get_ydata(), float) for ln in ax.get_lines()])
    _path_limits(ax, xs, ys)
    ax.pputils_runs = [(res, color, "-")]


def update_provenance(fig, *results: SimulationResult) -> None:
    """New provenance line and crossing note for ``fig`` (in place)."""
    import textwrap

    text = provenance_text(*results)
    fig.pputils_provenance = text
    for t in fig.texts:
        if t.get_gid() == "pp-provenance":
            chars = max(40, int(fig.get_size_inches()[0] * 72 / (0.52 * t.get_fontsize())))
            t.set_text("\n".join(textwrap.wrap(text, chars)))
    sup = getattr(fig, "_suptitle", None)
    if sup is not None:
        sup.set_text("")
    crossing_note(fig, *results)


def live(fig, update) -> "plt.Figure":
    """Mark ``fig`` as updatable in place: ``fig.pputils_update(**values)`` redraws it for new values.

    The live explorer (:func:`pputils.interactive.widgets.explore`) then keeps one figure and
    re-renders it instead of building a new one for every slider move.
    """
    fig.pputils_update = update
    return fig


#: a kept figure's axes keep their view while the new data fits inside it and spans at least this
#: share of it, in x and in y (:func:`draw_live`)
HOLD_SHARE = 0.6


def views(fig) -> list:
    """The (x, y) limits of each axes of ``fig`` as drawn (equal-aspect boxes adjusted)."""
    for ax in fig.axes:
        ax.apply_aspect()
    return [(ax.get_xlim(), ax.get_ylim()) for ax in fig.axes]


def _view(axis, old: tuple, new: tuple) -> tuple:
    """``old`` while ``new`` fits in it and spans :data:`HOLD_SHARE` of it; else ``new`` widened
    to the next half tick step at both ends (so that a view that grows does not grow at every move)."""
    (a0, a1), (b0, b1) = sorted(old), sorted(new)
    if a0 <= b0 and b1 <= a1 and b1 - b0 >= HOLD_SHARE * (a1 - a0):
        return old
    ticks = axis.get_major_locator().tick_values(b0, b1)
    half = 0.5 * float(ticks[1] - ticks[0]) if len(ticks) > 1 and axis.get_scale() == "linear" else 0.0
    if not half > 0:
        return new
    lo, hi = half * math.floor(b0 / half), half * math.ceil(b1 / half)
    return (lo, hi) if new[0] <= new[1] else (hi, lo)


def _frame_parts(ax) -> set:
    """What of ``ax`` changes only with its view, box, legend or titles: those, the background,
    spines, ticks and their labels."""
    return {ax.patch, ax.xaxis, ax.yaxis, ax.get_legend(), *ax.spines.values(), ax.title, ax._left_title, ax._right_title}


def draw_live(fig, before: list | None = None) -> str:
    """Draw the kept figure of a live explorer after ``fig.pputils_update``; returns "blit" or "full".

    ``before`` (:func:`views` before the update): each axes keeps that view while its new data
    fits inside it and spans at least :data:`HOLD_SHARE` of it, and grows to half tick steps
    when it must grow; a clipped-spike panel (:func:`robust_ylim`) is marked again in the view
    kept. When no view, axes box, legend or title changed, the frame of the last full draw (axes
    backgrounds, spines, ticks and their labels, legends, titles) is restored and only the rest
    (the data and the figure's texts) is drawn on it: the pixels of a full draw except where a curve
    meets a spine, in a fraction of its time (tick labels are most of a draw). Otherwise the
    figure is drawn in full and its frame kept for the next move.
    """
    for ax, (x, y) in zip(fig.axes, before or ()):
        ax.set_xlim(_view(ax.xaxis, x, ax.get_xlim()))
        if (y2 := _view(ax.yaxis, y, ax.get_ylim())) != ax.get_ylim():
            ax.set_ylim(y2)
            if getattr(ax, "pputils_robust", False):
                mark_clipped(ax)
    key = (views(fig), [ax.get_position().bounds for ax in fig.axes],
           [(id(leg), [t.get_text() for t in leg.texts]) if (leg := ax.get_legend()) else None for ax in fig.axes],
           [(t.get_text(), ax.titleOffsetTrans.to_values()) for ax in fig.axes for t in (ax.title, ax._left_title, ax._right_title)])
    rest = [a for ax in fig.axes for frame in [_frame_parts(ax)]       # in the order Axes.draw draws them
            for a in sorted(ax.get_children(), key=lambda a: a.get_zorder()) if a not in frame]
    rest += _fig_texts(fig)
    canvas, kept = fig.canvas, getattr(fig, "_pp_frame", None)
    how = "blit" if kept is not None and kept[0] == key else "full"
    if how == "blit":
        canvas.restore_region(kept[1])
    else:
        shown = [a.get_visible() for a in rest]
        for a in rest:
            a.set_visible(False)
        canvas.draw()
        fig._pp_frame = (key, canvas.copy_from_bbox(fig.bbox))
        for a, s in zip(rest, shown):
            a.set_visible(s)
    for a in rest:
        fig.draw_artist(a)
    return how


def _fig_texts(fig) -> list:
    sup = getattr(fig, "_suptitle", None)
    return [*fig.texts, *([sup] if sup is not None else [])]


def frozen_layout(fig, dpi: float = NOTEBOOK_DPI, margin: float = 0.1) -> tuple:
    """The layout of ``fig`` at ``dpi`` (one pass of its layout engine), cropped to its tight box
    and ``margin`` inches around it.

    Returns ``((width, height), axes positions, figure-text positions, legends outside)``:
    inches, fractions of the cropped figure (``None`` for an inset, which follows its
    parent), and which legends :func:`place_legends` put outside (see :func:`fixed_legends`).
    :func:`draw_in` gives it to ``fig`` or to another figure of the same function.
    """
    fig.set_dpi(dpi)
    fig.draw_without_rendering()
    box = fig.get_tightbbox().padded(margin)
    W0, H0 = fig.get_size_inches()

    def moved(x, y):   # figure fraction before -> after the crop
        return (x * W0 - box.x0) / box.width, (y * H0 - box.y0) / box.height

    axes = [None if getattr(ax, "pputils_inset_of", None) is not None else
            (*moved(p.x0, p.y0), p.width * W0 / box.width, p.height * H0 / box.height)
            for ax in fig.axes for p in [ax.get_position()]]
    return (box.width, box.height), axes, [moved(*t.get_position()) for t in _fig_texts(fig)], _outside(fig)


def draw_in(fig, layout: tuple, dpi: float = NOTEBOOK_DPI):
    """Give ``fig`` the size and positions of ``layout`` (:func:`frozen_layout`), no layout
    engine, and draw its canvas once; returns ``fig``."""
    size, axes, texts, _ = layout
    fig.set_layout_engine(None)
    fig.set_dpi(dpi)
    fig.set_size_inches(*size)
    for ax, pos in zip(fig.axes, axes):
        if pos is not None:
            ax.set_position(pos)
    for t, xy in zip(_fig_texts(fig), texts):
        t.set_position(xy)
    renderer = fig.canvas.get_renderer()    # one mathtext parser for every figure drawn here: each
    renderer.mathtext_parser = _MATHTEXT.setdefault("parser", renderer.mathtext_parser)  # parses a label once
    fig.canvas.draw()
    return fig


_MATHTEXT: dict = {}
os.register_at_fork(after_in_child=_MATHTEXT.clear)   # its fonts are not fork-safe (as matplotlib's font cache)


def fits(fig) -> bool:
    """Whether the drawn ``fig`` fits its canvas (after :func:`draw_in`): its axes, with their
    ticks, labels, titles and legends, and its figure texts inside it, no two of them
    overlapping, and no legend on the data (:func:`legend_overlap`)."""
    from matplotlib.transforms import Bbox

    r = fig.canvas.get_renderer()
    w, h = fig.canvas.get_width_height()
    canvas = Bbox([[-0.5, -0.5], [w + 0.5, h + 0.5]])
    boxes = [ax.get_tightbbox(r) for ax in fig.axes if getattr(ax, "pputils_inset_of", None) is None]  # insets: in theirs
    boxes += [t.get_window_extent(r) for t in _fig_texts(fig) if t.get_visible() and t.get_text()]
    return all(canvas.x0 <= b.x0 and b.x1 <= canvas.x1 and canvas.y0 <= b.y0 and b.y1 <= canvas.y1 for b in boxes) \
        and not any(_overlap(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:]) \
        and all(legend_overlap(ax) == 0 for ax in fig.axes)


def freeze_layout(fig, dpi: float = NOTEBOOK_DPI) -> None:
    """Lay ``fig`` out once for fast re-renders (live explorers).

    Every legend goes outside its axes (so no legend can cover data, whatever the values),
    the figure is cropped to its tight box (the provenance line included) at ``dpi``
    (:func:`frozen_layout`), and the layout is kept: no layout engine, and titles and axis
    labels stay where this layout put them (matplotlib would otherwise measure every tick
    label again on each draw); its canvas is drawn.
    """
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None and not getattr(leg, "_pp_outside", False):
            _legend_outside(ax, leg)
    draw_in(fig, frozen_layout(fig, dpi), dpi)
    for ax in fig.axes:
        ax._autotitlepos = False                # keep the title where it is
        ax.xaxis._autolabelpos = False          # and the axis labels
        ax.yaxis._autolabelpos = False


def detach(fig) -> "plt.Figure":
    """Take ``fig`` out of pyplot and give it its own Agg canvas; returns it.

    A live explorer keeps its figure across cells. Left in pyplot, the inline backend would
    show it under the widget when the cell ends and then close it, and closing a figure
    (matplotlib >= 3.10) resets its canvas to a ``FigureCanvasBase`` that cannot render.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    plt.close(fig)
    FigureCanvasAgg(fig)
    return fig


def render_live(fig, colors: int | None = None) -> bytes:
    """PNG of the drawn canvas of ``fig``, no metadata: fast to encode (a live explorer's image),
    or reduced to a palette of ``colors`` colours and compressed harder (a static frame)."""
    import io

    from PIL import Image

    w, h = fig.canvas.get_width_height()
    img = Image.frombuffer("RGBA", (w, h), fig.canvas.buffer_rgba(), "raw", "RGBA", 0, 1).convert("RGB")
    buf = io.BytesIO()
    if colors is None:
        img.save(buf, format="png", compress_level=1)
    else:
        img.quantize(colors=colors, method=Image.Quantize.FASTOCTREE).save(buf, format="png", compress_level=7)
    return buf.getvalue()


#: the stylesheet link of matplotlib's animation template (``matplotlib._animation_data``): a request
#: to a CDN, which the offline site and the notebooks drop (the player works without its icons' font)
CDN_STYLESHEET = re.compile(r'<link rel="stylesheet"\s+href="https://maxcdn\.bootstrapcdn\.com/font-awesome/[^"]*">')
