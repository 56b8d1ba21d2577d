"""Figures of the part "Beyond the thesis": limit studies on a robot with limits, chapter-4 laws in the ROS loop.

Everything heavy is precomputed (``book/data/limits.parquet`` by ``scripts/limit_studies.py``,
``book/data/ros_tv.json`` by ``scripts/ros_tv.py``); these functions only draw.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

from ..beyond import limit_studies as ls

__all__ = ["scan_figure", "map_figure", "design_figure", "rate_figure", "e3_figure", "run_figure",
           "break_table", "design_rows", "rate_rows", "fmt_level"]

_UNITS = {"speed_scale": "x Pioneer limits", "noise": "sigma (m, rad)", "delay": "s"}
_TITLES = {"speed_scale": "wheel-speed limit", "noise": "pose noise", "delay": "control delay"}
_MARK = dict(marker="*", ms=14, mec="k", mfc="gold", ls="none")


def _label(law, ref):
    return f"({law}) {ref}" if ref else f"({law})"


def fmt_level(name: str, level) -> str:
    """A scan level as text: 'none' for an unlimited wheel speed, else the number with its unit."""
    if level is None:
        return "none"
    if level == "baseline":
        return "at 100 Hz already"
    if name == "speed_scale":
        return f"{level:g} x ({1.2 * level:.2g} m/s)"
    if name == "delay":
        return f"{1000 * level:g} ms"
    return f"{level:g}"


def _xpos(name: str, levels):
    """Positions on the x axis: the scan index (levels are not evenly spaced; 'none' first)."""
    return np.arange(len(levels))


def scan_figure(cols: dict, stat: str = "crossed"):
    """Fraction of runs crossing a bound (``stat="crossed"``) or the smallest relative margin
    (``"min_rel_margin"``) against each limit, one line per law."""
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6), layout="constrained", sharey=True)
    for ax, name in zip(axes, ls.LEVELS):
        levels = ls.LEVELS[name]
        x = _xpos(name, levels)
        for i, (law, ref) in enumerate(ls.CASES):
            sc = ls.scan(cols, name, law, ref)
            y = np.array(sc[stat], dtype=float)
            if stat == "min_rel_margin":
                y = np.maximum(y, -1.05)
            ax.plot(x, y, marker="os^vD<>ph"[i], ms=4, lw=1.2, color=f"C{i}", label=_label(law, ref))
        ax.set_xticks(x, ["none" if v is None else f"{v:g}" for v in levels])
        ax.set_xlabel(f"{_TITLES[name]} [{_UNITS[name]}]")
        ax.set_title(_TITLES[name])
        ax.plot([x[0]], [ax.get_ylim()[0]], **{**_MARK, "ms": 0})
        ax.axvline(x[0], color="0.75", lw=6, alpha=0.4, zorder=0)
        if name == "speed_scale":
            ax.axvline(levels.index(1.0), color="k", lw=0.8, ls=":")
            ax.text(levels.index(1.0) + 0.05, 0.02, "Pioneer", fontsize="small", transform=ax.get_xaxis_transform())
        if stat == "min_rel_margin":
            ax.axhline(0.0, color="r", lw=0.8)
    axes[0].set_ylabel("fraction of runs crossing a bound" if stat == "crossed"
                       else "smallest relative margin (clipped at -1)")
    axes[-1].legend(fontsize="x-small", loc="best", ncols=1)
    return fig


def map_figure(cols: dict, cases=None):
    """Fraction of runs crossing a bound, on the grid wheel-speed limit x delay, per law.

    The star marks the thesis' setting (no limit, no delay); the dotted column the Pioneer's speeds.
    """
    cases = cases or ls.CASES
    n = len(cases)
    ncol = 3
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 3.1 * nrow), layout="constrained", squeeze=False)
    im = None
    for ax, (law, ref) in zip(axes.flat, cases):
        xs, ys, Z = ls.grid(cols, law, ref, stat="crossed")
        im = ax.imshow(Z, origin="lower", cmap="RdYlGn_r", vmin=0, vmax=1, aspect="auto")
        for i in range(Z.shape[0]):
            for j in range(Z.shape[1]):
                if np.isfinite(Z[i, j]):
                    ax.text(j, i, f"{100 * Z[i, j]:.0f}%", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(xs)), ["none" if v is None else f"{v:g}" for v in xs], fontsize="small")
        ax.set_yticks(range(len(ys)), [f"{1000 * v:g}" for v in ys], fontsize="small")
        ax.plot([-0.32], [-0.3], **{**_MARK, "ms": 10})
        ax.axvline(xs.index(1.0), color="k", lw=0.8, ls=":")
        ax.set_title(_label(law, ref), fontsize="medium")
        ax.set_xlabel("wheel limit [x Pioneer]", fontsize="small")
        ax.set_ylabel("delay [ms]", fontsize="small")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.colorbar(im, ax=axes, shrink=0.6, label="fraction of runs crossing a bound")
    return fig


def design_rows(cols: dict) -> list[dict]:
    """:func:`pputils.beyond.limit_studies.design_table` (one row per thesis / re-tuned setting)."""
    return ls.design_table(cols)


def design_figure(rows: list[dict], delay: float = 0.0):
    """Wheel demand of each setting (thesis: open marker, re-tuned: filled) against the fraction of
    runs crossing a bound with the Pioneer's limits at ``delay``."""
    fig, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    labels = []
    for r in rows:
        key = (r["law"], r["reference"] or None)
        i = ls.CASES.index(key)
        thesis = not r["params"]
        ax.scatter(r["peak_demand"], r[f"crossed_pioneer_{delay:g}"], s=60, color=f"C{i}",
                   marker="os^vD<>ph"[i], facecolors="none" if thesis else f"C{i}",
                   label=_label(*key) if key not in labels else None)
        labels.append(key)
    ax.axvline(1.2, color="k", ls=":", lw=0.8)
    ax.text(1.25, 0.95, "Pioneer wheel limit 1.2 m/s", fontsize="small", transform=ax.get_xaxis_transform())
    ax.set_xscale("log")
    ax.set_xlabel("largest wheel speed the law asks for, no limits [m/s] (open: thesis gains)")
    ax.set_ylabel(f"fraction crossing, Pioneer limits, delay {1000 * delay:g} ms")
    ax.legend(fontsize="x-small", ncols=2)
    return fig


def break_table(cols: dict) -> str:
    """A markdown table of the break points per law (mildest level at which a run crossed a bound)."""
    bp = ls.break_points(cols)
    lines = ["| law | wheel-speed limit | pose noise sigma | delay |", "|---|---|---|---|"]
    for (law, ref) in ls.CASES:
        e = bp[f"{law} {ref or ''}".strip()]
        lines.append(f"| {_label(law, ref)} | {fmt_level('speed_scale', e['speed_scale'])} | "
                     f"{fmt_level('noise', e['noise'])} | {fmt_level('delay', e['delay'])} |")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- ROS loop

def rate_rows(data: dict, integrator: str = "rk4") -> list[dict]:
    """Per case of the stored rate study: law, reference, fastest breaking rate, slowest safe rate, gap."""
    out = []
    for c in data["cases"]:
        s = c[integrator]
        out.append({"law": c["law"], "reference": c["reference"], "break_rate": s["break_rate"],
                    "holds_above": s["holds_above"], "max_abs_de3": c["max_abs_de3"],
                    "rel_margin_ros": c["rel_margin_ros"], "rel_margin_continuous": c["rel_margin_continuous"]})
    return out


def rate_figure(data: dict):
    """Smallest relative margin of e3 against the controller rate, per law (solid: RK4 reference, dashed: Euler)."""
    fig, ax = plt.subplots(figsize=(8.5, 4), layout="constrained")
    rates = np.array(data["rates"])
    for i, c in enumerate(data["cases"]):
        for integ, style in (("rk4", "-"), ("euler", "--")):
            if integ not in c:
                continue
            y = np.maximum(np.array(c[integ]["rel_margin"], dtype=float), -1.05)
            ax.plot(rates, y, style, marker="o" if integ == "rk4" else None, ms=3, color=f"C{i}",
                    label=_label(c["law"], c["reference"]) if integ == "rk4" else None)
    ax.axhline(0.0, color="r", lw=0.8)
    ax.axvline(62.5, color="k", ls=":", lw=0.8)
    ax.text(60, 0.97, "turtlesim 62.5 Hz", ha="right", va="top", fontsize="small", transform=ax.get_xaxis_transform())
    ax.set_xscale("log")
    ax.set_xlabel("controller rate [Hz]")
    ax.set_ylabel("smallest (bound - |e3|)/bound, clipped at -1")
    ax.legend(fontsize="x-small", ncols=1, loc="center left")
    return fig


def e3_figure(logs, res=None, title: str = "", t_max: float | None = None):
    """e3 of turtlesim runs at several rates (and the continuous run) inside the bound +-(pi/2) rho,
    over the first ``t_max`` seconds (default: all), and the paths."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), layout="constrained")
    ax = axes[0]
    if res is not None:
        ax.plot(res.t, res.e3, color="k", lw=2.2, alpha=0.35, label="continuous (simulate)")
    for i, log in enumerate(logs):
        ax.plot(log.t, log.e3, color=f"C{i}", lw=1.1, label=f"turtlesim, {log.rate:g} Hz")
        axes[1].plot(log.x, log.y, color=f"C{i}", lw=1.1, label=f"{log.rate:g} Hz")
    b = logs[0]
    ax.plot(b.t, b.bound, "r--", lw=0.9, label="bound")
    ax.plot(b.t, -b.bound, "r--", lw=0.9)
    ax.set_ylim(-1.3 * float(np.max(b.bound)), 1.3 * float(np.max(b.bound)))
    if t_max is not None:
        ax.set_xlim(0, t_max)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("e3 [rad]")
    ax.set_title(title or "heading error e3")
    ax.legend(fontsize="x-small")
    if res is not None:
        gx, gy, _ = b.goal
        axes[1].plot(res.x + gx, res.y + gy, color="k", lw=2.2, alpha=0.35, label="continuous")
    axes[1].plot([b.goal[0]], [b.goal[1]], **_MARK)
    axes[1].set_aspect("equal", adjustable="datalim")
    axes[1].set_xlabel("x [m] (turtlesim window)")
    axes[1].set_ylabel("y [m]")
    axes[1].set_title("path")
    axes[1].legend(fontsize="x-small")
    return fig


def run_figure(ideal, limited, labels=("ideal unicycle", "Pioneer limits")):
    """One law on the ideal robot and on a limited one: the bounded coordinate(s) and the wheel speeds."""
    names = list(ideal.bounds)
    fig, axes = plt.subplots(1, len(names) + 1, figsize=(11, 3.4), layout="constrained", squeeze=False)
    axes = axes[0]
    for ax, name in zip(axes, names):
        for res, style, lab in ((ideal, "-", labels[0]), (limited, "-", labels[1])):
            ax.plot(res.t, res.coords[name], style, lw=1.2, label=lab)
        lo, hi = ideal.bounds[name]
        ax.plot(ideal.t, lo, "r--", lw=0.8)
        ax.plot(ideal.t, hi, "r--", lw=0.8, label="bound")
        ax.set_xlabel("t [s]")
        ax.set_title(name)
        ax.legend(fontsize="x-small")
    ax = axes[-1]
    tr = limited.extra["robot"].track
    for res, lab in ((ideal, labels[0]), (limited, labels[1])):
        vr = res.v + 0.5 * tr * res.omega
        vl = res.v - 0.5 * tr * res.omega
        ax.plot(res.t, np.maximum(np.abs(vr), np.abs(vl)), lw=1.2, label=lab)
    ax.axhline(1.2, color="k", ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_title("faster wheel's rim speed [m/s]")
    ax.legend(fontsize="x-small")
    return fig
