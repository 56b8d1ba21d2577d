"""Figures of chapter 5 (the ROS/turtlesim simulations), drawn from the replica :mod:`pputils.ros.turtlesim`.

* 5.1, 5.2: the ROS computation graph and the node/topic graph of the thesis' set-up,
  drawn with matplotlib;
* 5.3-5.6: the turtle's path in the turtlesim window and x, y, theta over time under
  the laws (3.3), (3.5), (3.13), (3.16), from (5.544445, 5.544445, 0) to (9, 9, 0);
* :func:`rate_study`: how the controller rate changes the bounded laws' behaviour;
* :func:`animate`: a small matplotlib animation of the turtle (``to_jshtml`` on the site).
"""
from __future__ import annotations

import math
from functools import lru_cache

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import animation
from matplotlib.patches import Ellipse, FancyArrowPatch, FancyBboxPatch

from . import plotting
from .. import checks
from ..registry import LAWS, turtlesim_laws
from ..ros import turtlesim as ts
from . import check_law_key, check_options, register

__all__ = ["GOAL", "T_FINAL", "TURTLE_BLUE", "plot_window", "plot_pose_history", "turtle_figure",
           "rate_study", "rate_table", "rate_figure", "animate", "RATES", "turtle_summary", "turtle_run"]

GOAL = (9.0, 9.0, 0.0)
#: simulated time of Figs 5.3-5.6 (ours; the thesis does not say), from the registry entries
#: (``Law.turtlesim_t_final``)
T_FINAL = {key: LAWS[key].turtlesim_t_final for key in turtlesim_laws()}
#: turtlesim's default background colour (RGB 69, 86, 255)
TURTLE_BLUE = (69 / 255, 86 / 255, 1.0)


# ----------------------------------------------------------------------------- panels

def _turtle(ax, x, y, theta, size=0.35, color="#7fd17f", **kw):
    return plotting.draw_unicycle(ax, x, y, theta, size=size, color=color, **kw)


def plot_window(ax, log: ts.TurtleLog, *, color: str = "white", style: str = "-", label: str | None = None,
                title: str | None = None, background: bool = True):
    """The turtlesim window (11.09 m square, blue) with the turtle's path, start and goal."""
    if background:
        ax.set_facecolor(TURTLE_BLUE)
        ax.set_xlim(0, ts.WINDOW)
        ax.set_ylim(0, ts.WINDOW)
        ax.set_aspect("equal")
        gx, gy, _ = log.goal
        ax.plot([gx], [gy], marker="*", ms=13, color="gold", ls="none", label="goal", zorder=4)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    ax.plot(log.x, log.y, style, color=color, lw=1.6, label=label)
    _turtle(ax, log.x[0], log.y[0], log.theta[0], alpha=0.6)
    _turtle(ax, log.x[-1], log.y[-1], log.theta[-1])
    ax.set_title(title or "turtlesim window")
    return ax


def plot_pose_history(ax, log: ts.TurtleLog, *, style: str = "-", suffix: str = "", title: str | None = None):
    """x, y, theta of the turtle over time (as the thesis' right-hand panels)."""
    for name, c in (("x", "C0"), ("y", "C1"), ("theta", "C2")):
        ax.plot(log.t, getattr(log, name), style, color=c, label=plotting.LABELS[name].split(" [")[0] + suffix)
    plotting._time_axis(ax, log.t)
    ax.set_ylabel(plotting.unit_label(["x", "y", "theta"]))
    ax.legend(loc="best")
    ax.set_title(title or "turtle coordinates")
    return ax


def provenance_ros(fig, *logs: ts.TurtleLog) -> plt.Figure:
    """Provenance line of a turtlesim figure (law, controller rate, parameters), by :func:`plotting.provenance`."""
    parts = []
    for log in logs:
        params = ", ".join(f"{k}={v:.4g}" for k, v in log.params.items())
        parts.append(f"law {log.law} at {log.rate:g} Hz, turtlesim dt={ts.DT:g} s: "
                     f"start=({log.q0[0]:.6g}, {log.q0[1]:.6g}, {log.q0[2]:.3g}); {params}")
    return plotting.provenance(fig, note=" | ".join(parts))


def turtle_run(law: str, rate: float = 62.5, t_final: float | None = None, x0: float | None = None,
               y0: float | None = None, theta0: float | None = None, *, q0=ts.CENTER, **params) -> ts.TurtleLog:
    """:func:`pputils.ros.turtlesim.run` from ``q0`` (default: the spawn pose; ``x0``, ``y0``,
    ``theta0`` replace one component) towards ``GOAL`` with the chapter's ``T_FINAL``, cached."""
    from .polar import initial_pose
    law = check_law_key(law)
    t_final = T_FINAL.get(law, 10.0) if t_final is None else checks.positive(t_final, "t_final")
    start = checks.pose(initial_pose(q0, x0, y0, theta0), "q0")
    return _turtle_cached(law, checks.positive(rate, "rate"), t_final, start,
                          tuple(sorted(check_options(params).items())))


@lru_cache(maxsize=128)
def _turtle_cached(law, rate, t_final, start, items) -> ts.TurtleLog:
    return ts.run(law, rate=rate, t_final=t_final, start=start, goal=GOAL, **dict(items)).freeze()  # cached


def turtle_figure(laws: list[str], rate: float = 62.5, t_final: float | None = None,
                  x0: float | None = None, y0: float | None = None, theta0: float | None = None, *,
                  q0=ts.CENTER, **params) -> plt.Figure:
    """(a) path in the window and (b) x, y, theta over time; a second law is drawn dashed."""
    fig, axes = plotting.new_figure(1, 2, width=10.0, height=4.4, squeeze=False)
    logs = []
    for i, law in enumerate(laws):
        log = turtle_run(law, rate, t_final, x0, y0, theta0, q0=q0, **params)
        logs.append(log)
        style = ("-", "--")[i]
        label = f"({law})" if len(laws) > 1 else None
        plot_window(axes[0, 0], log, color=("white", "#ffb0b0")[i], style=style, label=label,
                    title="(a) turtlesim window", background=i == 0)
        plot_pose_history(axes[0, 1], log, style=style, suffix=f" ({law})" if len(laws) > 1 else "",
                          title="(b) x, y, θ over time")
    axes[0, 0].legend(loc="lower right")
    provenance_ros(fig, *logs)
    return fig


# ----------------------------------------------------------------------------- 5.1, 5.2 diagrams

def _box(ax, xy, text, kind="node", w=2.6, h=0.9, fc=None):
    x, y = xy
    if kind == "node":
        ax.add_patch(Ellipse((x, y), w, h, fc=fc or "#dde8f7", ec="#1f4e8c", lw=1.4))
    else:
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="square,pad=0.02",
                                    fc=fc or "#fff3d6", ec="#a06a00", lw=1.2))
    ax.text(x, y, text, ha="center", va="center", fontsize=10.5)


def _arrow(ax, a, b, text=None, style="-|>", ls="-", color="0.2", rad=0.0, offset=(0, 0.18)):
    ax.add_patch(FancyArrowPatch(a, b, arrowstyle=style, mutation_scale=14, lw=1.3, color=color, ls=ls,
                                 connectionstyle=f"arc3,rad={rad}", shrinkA=4, shrinkB=4))
    if text:
        mx, my = (a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1]
        ax.text(mx, my, text, ha="center", va="bottom", fontsize=10, color=color)


def _canvas(width=9.0, height=4.0, xlim=(0, 10), ylim=(0, 4.5)):
    fig, ax = plt.subplots(figsize=(width, height), layout="constrained")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


@register("5.1")
def fig_5_1() -> plt.Figure:
    """Fig 5.1: ROS computation graph concepts: a master, two nodes, a topic and its messages."""
    fig, ax = _canvas()
    _box(ax, (5.0, 3.8), "ROS Master\n(name service)", kind="node", w=3.0, h=0.9, fc="#eeeeee")
    _box(ax, (1.6, 1.2), "Node\n(publisher)")
    _box(ax, (8.4, 1.2), "Node\n(subscriber)")
    _box(ax, (5.0, 1.2), "topic", kind="topic", w=1.6, h=0.6)
    _arrow(ax, (2.0, 1.75), (4.2, 3.45), "advertise", ls="--", color="0.45", offset=(-0.5, 0.0))
    _arrow(ax, (8.0, 1.75), (5.8, 3.45), "subscribe", ls="--", color="0.45", offset=(0.5, 0.0))
    _arrow(ax, (2.9, 1.2), (4.2, 1.2), "publish", offset=(0, 0.12))
    _arrow(ax, (5.8, 1.2), (7.1, 1.2), "messages", offset=(0, 0.12))
    _arrow(ax, (7.4, 0.6), (2.6, 0.6), "direct peer-to-peer connection (set up through the master)",
           style="<|-|>", ls=":", color="0.45", rad=-0.25, offset=(0, -1.0))
    ax.set_ylim(-0.9, 4.5)
    return fig


@register("5.2")
def fig_5_2(version: str = "fuerte") -> plt.Figure:
    """Fig 5.2: node/topic graph of the thesis' set-up (as rqt_graph draws it).

    ``version="fuerte"`` (the thesis): topics ``/turtle1/command_velocity``,
    ``/turtle1/pose``, ``/turtle1/color_sensor``; ``"hydro"`` renames the command
    topic to ``/turtle1/cmd_vel``.
    """
    if version not in ("fuerte", "hydro"):
        raise ValueError(f"version must be 'fuerte' or 'hydro', got {version!r}")
    cmd = "/turtle1/command_velocity" if version == "fuerte" else "/turtle1/cmd_vel"
    msg = "turtlesim/Velocity" if version == "fuerte" else "geometry_msgs/Twist"
    fig, ax = _canvas(9.5, 3.6, (0, 11), (0, 4.2))
    _box(ax, (1.6, 2.1), "/controller_node", w=3.0)
    _box(ax, (9.3, 2.1), "/turtlesim_node", w=3.0)
    _box(ax, (5.5, 3.4), f"{cmd}\n[{msg}]", kind="topic", w=3.9, h=0.75)
    _box(ax, (5.5, 2.0), "/turtle1/pose\n[turtlesim/Pose]", kind="topic", w=3.9, h=0.75)
    _box(ax, (5.5, 0.6), "/turtle1/color_sensor\n[turtlesim/Color]", kind="topic", w=3.9, h=0.75)
    _arrow(ax, (2.3, 2.55), (3.5, 3.3))
    _arrow(ax, (7.5, 3.3), (8.6, 2.55))
    _arrow(ax, (7.8, 2.05), (7.5, 2.0))
    _arrow(ax, (3.5, 2.0), (3.1, 2.05))
    _arrow(ax, (8.6, 1.65), (7.5, 0.75))
    ax.text(5.5, 4.05, "ROS " + version.capitalize(), ha="center", fontsize=10, color="0.4")
    return fig


# ----------------------------------------------------------------------------- 5.3-5.6

@register("5.3")
def fig_5_3(rate: float = 62.5, **kw) -> plt.Figure:
    """Fig 5.3: the original polar law (3.3) in turtlesim, k = (1, 3, 2)."""
    return turtle_figure(["3.3"], rate, **kw)


@register("5.4")
def fig_5_4(rate: float = 62.5, **kw) -> plt.Figure:
    """Fig 5.4: PP on the distance (3.5) in turtlesim, k = (0.02, 20, 2)."""
    return turtle_figure(["3.5"], rate, **kw)


@register("5.5")
def fig_5_5(rate: float = 62.5, corrected: bool = True, **kw) -> plt.Figure:
    """Fig 5.5: bound on gamma in turtlesim with law 3.13c, the derivation's law (as Fig 3.8).

    ``corrected=False`` draws (3.13) as printed, shown beside it unnumbered: it reaches the
    position but leaves the heading off.
    """
    return turtle_figure(["3.13c"] if corrected else ["3.13"], rate, **kw)


@register("5.6")
def fig_5_6(rate: float = 62.5, corrected: bool = True, **kw) -> plt.Figure:
    """Fig 5.6: bounds on r and gamma (3.16) in turtlesim; ``corrected`` adds (3.16c) dashed."""
    return turtle_figure(["3.16", "3.16c"] if corrected else ["3.16"], rate, **kw)


# ----------------------------------------------------------------------------- rate study

#: controller rates of the sweep (Hz), from turtlesim's own 62.5 Hz down
RATES = (62.5, 50.0, 40.0, 31.25, 25.0, 20.0, 15.0, 12.5, 10.0, 8.0, 6.25, 5.0, 4.0, 3.0, 2.0, 1.0)
#: the bounded laws chapter 5 runs (registry: ``turtlesim_t_final`` set and bounds)
BOUNDED_POLAR = turtlesim_laws(bounded=True)


def rate_study(laws=BOUNDED_POLAR, rates=RATES, t_final: float = 10.0) -> list[dict]:
    """Run every law at every controller rate; one row per (law, rate).

    Row keys: ``law, rate, broken`` (bool), ``coordinate, t_break`` (first logged pose
    outside a bound), ``margin`` (smallest margin over the bounded coordinates, before any
    break), ``error`` (final |position error| + |heading error|).
    """
    rows = []
    for law in laws:
        for rate in rates:
            log = turtle_run(law, rate, t_final)
            br = log.bound_break
            rows.append({"law": law, "rate": float(rate), "broken": br is not None,
                         "coordinate": br[1] if br else "", "t_break": br[0] if br else math.nan,
                         "margin": min(log.margins.values()), "margins": dict(log.margins),
                         "error": float(log.error()[-1])})
    return rows


def rate_table(rows: list[dict]) -> str:
    """Per law: down to which rate every bound held (all faster rates too), the fastest rate at which one broke,
    and the list of rates at which every bound held (the sweep is not always monotonic)."""
    out = []
    for law in dict.fromkeys(r["law"] for r in rows):
        mine = [r for r in rows if r["law"] == law]
        ok = [r["rate"] for r in mine if not r["broken"]]
        bad = [r for r in mine if r["broken"]]
        top_bad = max(bad, key=lambda r: r["rate"]) if bad else None
        held_all_above = [r["rate"] for r in mine if not r["broken"] and (top_bad is None or r["rate"] > top_bad["rate"])]
        out.append({
            "law": law,
            "bounds hold down to [Hz]": f"{min(held_all_above):g}" if held_all_above else "never",
            "first break at [Hz]": f"{top_bad['rate']:g}" if top_bad else f"none >= {min(r['rate'] for r in mine):g}",
            "broken coordinate, time [s]": f"{top_bad['coordinate']}, {top_bad['t_break']:.3f}" if top_bad else "-",
            "margin at 62.5 Hz": next((f"{r['margin']:.3g}" for r in mine if r["rate"] == 62.5), "-"),
            "every bound held at [Hz]": ", ".join(f"{r:g}" for r in sorted(ok, reverse=True)) or "none",
        })
    return plotting.table(out, list(out[0]))


def rate_figure(rows: list[dict]) -> plt.Figure:
    """Smallest bound margin against the controller rate (crosses: a bound broke)."""
    fig, axes = plotting.new_figure(1, 2, width=10.0, height=3.6, squeeze=False)
    for i, law in enumerate(dict.fromkeys(r["law"] for r in rows)):
        mine = sorted((r for r in rows if r["law"] == law), key=lambda r: r["rate"])
        rates = np.array([r["rate"] for r in mine])
        marg = np.array([r["margin"] if not r["broken"] else np.nan for r in mine])
        axes[0, 0].plot(rates, marg, "o-", color=f"C{i}", label=f"({law})", ms=4)
        br = [r["rate"] for r in mine if r["broken"]]
        axes[0, 0].plot(br, np.zeros(len(br)), "x", color=f"C{i}", ms=8, mew=2)
        axes[0, 1].plot(rates, [max(r["error"], 1e-4) for r in mine], "o-", color=f"C{i}", label=f"({law})", ms=4)
    for ax in axes[0]:
        ax.set_xscale("log")
        ax.set_xlabel("controller rate [Hz]")
        ax.axvline(62.5, color="0.6", lw=0.8, ls=":")
        ax.legend()
    axes[0, 0].set_title("smallest bound margin (x on 0: a bound broke)")
    axes[0, 1].set_yscale("log")
    axes[0, 1].set_title("final pose error after 10 s")
    return fig


# ----------------------------------------------------------------------------- animation

def animate(log: ts.TurtleLog, frames: int = 50, dpi: int = 60, interval: int = 80) -> animation.FuncAnimation:
    """A small animation of the turtle in its window (``frames`` frames, low dpi).

    Use ``anim.to_jshtml()`` to embed it; the figure is closed here so that the
    notebook shows no extra still image.
    """
    fig, ax = plt.subplots(figsize=(3.6, 3.6), dpi=dpi, layout="constrained")
    ax.set_facecolor(TURTLE_BLUE)
    ax.set_xlim(0, ts.WINDOW)
    ax.set_ylim(0, ts.WINDOW)
    ax.set_aspect("equal")
    ax.set_xticks(range(0, 12, 2))
    ax.set_yticks(range(0, 12, 2))
    ax.plot([log.goal[0]], [log.goal[1]], marker="*", ms=11, color="gold", ls="none")
    trail, = ax.plot([], [], color="white", lw=1.5)
    body = ax.fill([], [], color="#7fd17f")[0]
    title = ax.set_title("", fontsize=9)
    idx = np.unique(np.linspace(0, len(log.t) - 1, frames).round().astype(int))
    shape = np.array([[1.0, 0.0], [-0.6, 0.5], [-0.6, -0.5]]) * 0.45

    def draw(k):
        i = idx[k]
        trail.set_data(log.x[:i + 1], log.y[:i + 1])
        c, s = math.cos(log.theta[i]), math.sin(log.theta[i])
        pts = shape @ np.array([[c, s], [-s, c]])
        body.set_xy(np.column_stack([log.x[i] + pts[:, 0], log.y[i] + pts[:, 1]]))
        title.set_text(f"law ({log.law}), t = {log.t[i]:.2f} s")
        return trail, body, title

    anim = _LightAnimation(fig, draw, frames=len(idx), interval=interval, blit=False)
    anim.alt = f"The turtle driven by law ({log.law}) along its white trail to the gold star, in turtlesim's window"
    plt.close(fig)
    return anim


_FRAME_URI = __import__("re").compile(r"data:image/png;base64,([A-Za-z0-9+/=\\\n]+)")


class _LightAnimation(animation.FuncAnimation):
    """A FuncAnimation whose ``to_jshtml`` frames are 32-colour PNGs (a third of the bytes:
    the chapter-5 page stays under 4 MB when it opens, issue 12), with a text alternative on the
    image and a name on the frame slider (``alt``)."""

    alt = "an animation"

    def to_jshtml(self, *args, **kwargs) -> str:
        import base64
        import io

        from PIL import Image

        def light(m) -> str:
            raw = base64.b64decode(m.group(1).replace("\\n", "").replace("\n", ""))
            img = Image.open(io.BytesIO(raw)).convert("RGB").quantize(colors=32, method=Image.Quantize.FASTOCTREE)
            out = io.BytesIO()
            img.save(out, format="png", optimize=True)
            return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode("ascii")

        out = plotting.CDN_STYLESHEET.sub("", _FRAME_URI.sub(light, super().to_jshtml(*args, **kwargs)))
        from html import escape
        return out.replace('<img id="_anim_img', f'<img alt="{escape(self.alt)}" id="_anim_img', 1).replace(
            '<input id="_anim_slider', '<input aria-label="frame of the animation" id="_anim_slider', 1)


def turtle_summary(*logs: ts.TurtleLog, tol: float = 0.01, arrival_tol: float = 0.05) -> str:
    """Text table under Figs 5.3-5.6: time to the goal, first arrival, final pose, peak inputs, bound margins.

    "Time to goal" is the book's settling time of the pose error below ``tol`` (as in every
    chapter); "first arrival" is the first instant the error is below ``arrival_tol``.
    """
    rows = []
    for log in logs:
        ttg = log.time_to_goal(tol)
        arr = log.first_arrival(arrival_tol)
        margins = ", ".join(f"{k} {m:.3g}" for k, m in log.margins.items()) or "-"
        rows.append({"law": log.law, "rate [Hz]": f"{log.rate:g}",
                     f"time to goal [s]": f"{ttg:.2f}" if ttg is not None else f"not within {log.t[-1]:.0f} s",
                     f"first arrival (< {arrival_tol:g}) [s]": f"{arr:.2f}" if arr is not None else "never",
                     "final (x, y, theta)": f"({log.x[-1]:.3f}, {log.y[-1]:.3f}, {log.theta[-1]:.3f})",
                     "peak |v|": f"{np.max(np.abs(log.v)):.3g}", "peak |omega|": f"{np.max(np.abs(log.omega)):.3g}",
                     "smallest margin": margins,
                     "bound broke": "no" if log.bound_break is None else f"{log.bound_break[1]} at {log.bound_break[0]:.3f} s"})
    return plotting.table(rows, list(rows[0]))
