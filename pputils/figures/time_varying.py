"""Figures of chapter 4 (time-varying control), keyed by the thesis' figure numbers.

Every function runs its simulation(s) with the thesis settings (the defaults of
:data:`pputils.LAWS`), draws all the panels of the thesis figure and returns the
matplotlib Figure. Keyword arguments are the settings a reader may change: the law's
parameters by their public names, the initial pose ``q0=(x, y, theta)`` (or one component
of it: ``x0``, ``y0``, ``theta0``, as the explorers' sliders do) and ``t_final``.

Every behaviour figure also takes ``compact=True``: errors, inputs and path only, the
quick view used by the interactive explorers (fewer panels render faster).

Panels of a "behaviour" figure (4.1-4.4, 4.6, 4.7, 4.9, 4.10, 4.12, 4.13):
(a) states x, y, theta; (b) errors e1, e2, e3; (c) inputs v, omega; (d) the reference
x_d and its velocity v_d; (e) the path.
"""
from __future__ import annotations

from functools import lru_cache

import matplotlib.pyplot as plt
import numpy as np

from . import plotting
from . import check_law_key, check_options, register
from .. import checks
from ..laws import TEXT_SETTINGS_4_23
from ..registry import LAWS
from .polar import initial_pose
from ..simulation import SimulationResult, simulate

__all__ = ["run", "behaviour_figure", "compact_figure", "paths_figure", "plot_reference", "run_4_23", "pose_error_at",
           "progress_table"]

Q0 = (-1.0, -1.0, 0.0)
#: output sampling of the figures (s): plenty for 60 s plots, and keeps drawing fast
DT_OUT = 0.02


def run(law: str, reference: str, q0=Q0, *, x0: float | None = None, y0: float | None = None,
        theta0: float | None = None, t_final: float | None = None, **params) -> SimulationResult:
    """Simulate a chapter-4 law with one desired-velocity generator from the pose ``q0``.

    Parameters
    ----------
    law : str
        ``"4.2"``, ``"4.13"``, ``"4.17"``, ``"4.20"`` or ``"4.23"``.
    reference : {"heating", "oscillator"}
        (4.4) or (4.8)-(4.9).
    q0 : (x, y, theta)
        Initial pose (m, m, rad); the thesis uses (-1, -1, 0).
    x0, y0, theta0 : float, optional
        Replace one component of ``q0`` (what a slider moves).
    t_final : float, optional
        Simulated time; default: the law's (60 s heating, 30 s oscillator, 60 s for 4.20).
    **params
        Law parameters; missing ones take the thesis' figure settings.
    """
    q0 = checks.pose(initial_pose(q0, x0, y0, theta0), "q0")
    t_final = checks.optional_positive(t_final, "t_final")
    items = tuple(sorted(check_options(params).items()))
    return _cached(check_law_key(law), check_options({"reference": reference})["reference"], q0, t_final, items,
                   plotting.crossings_shown())


@lru_cache(maxsize=256)
def _cached(law: str, reference: str, q0: tuple, t_final, items: tuple, to_crossing: bool = False) -> SimulationResult:
    # a figure and the table under it ask for the same run: simulate once (do not modify the result)
    if to_crossing:   # explorers: a run that crosses a bound is kept up to the crossing (marked)
        return plotting.frozen(plotting.simulate_to_crossing(simulate, law, q0, t_final=t_final, reference=reference,
                                                             dt=DT_OUT, **dict(items)))
    return plotting.frozen(simulate(law, q0, t_final=t_final, reference=reference, dt=DT_OUT, **dict(items)))


def compact_figure(results: list[SimulationResult]) -> plt.Figure:
    """Three panels (errors, inputs, path) of a behaviour figure: the quick view of the explorers."""
    fig, axes = plotting.new_figure(1, 3, width=10.0, height=3.3, squeeze=False)
    for i, res in enumerate(results):
        st = ("-", "--")[i % 2]
        plotting.plot_coords(axes[0, 0], res, ["e1", "e2", "e3"], title="errors", style=st)
        plotting.plot_inputs(axes[0, 1], res, title="inputs", style=st)
        plotting.plot_path(axes[0, 2], res, title="path", color=f"C{i}", style=st, n_poses=4)
    if len(results) > 1:
        for a in axes[0]:
            _dedupe_legend(a)
    plotting.provenance(fig, *results)
    return fig


def behaviour_figure(results: list[SimulationResult], labels: list[str] | None = None,
                     title: str | None = None, compact: bool = False) -> plt.Figure:
    """The five panels (a)-(e) of a chapter-4 behaviour figure; several runs are overlaid.

    ``compact=True`` draws only errors, inputs and path (:func:`compact_figure`).
    """
    if compact:
        return compact_figure(results)
    fig = plt.figure(figsize=(10.0, 9.6), layout="constrained")
    gs = fig.add_gridspec(3, 2, height_ratios=(1.0, 1.0, 1.25))
    zoom = any(plotting.oscillates_near_goal(r) for r in results)
    if zoom:   # (e) path and (f) the same near the goal, where the oscillating runs zig-zag
        bottom = gs[2, :].subgridspec(1, 2, width_ratios=(1.6, 1.0))
        cells = (gs[0, 0], gs[0, 1], gs[1, 0], gs[1, 1], bottom[0, 0], bottom[0, 1])
    else:
        cells = (gs[0, 0], gs[0, 1], gs[1, 0], gs[1, 1], gs[2, :])
    ax = {k: fig.add_subplot(g) for k, g in zip("abcdef", cells)}
    styles = ("-", "--", ":")
    names = ("solid", "dashed", "dotted")
    for i, res in enumerate(results):
        st = styles[i % len(styles)]
        plotting.plot_coords(ax["a"], res, ["x", "y", "theta"], title="(a) states", style=st)
        plotting.plot_coords(ax["b"], res, ["e1", "e2", "e3"], title="(b) errors", style=st)
        plotting.plot_inputs(ax["c"], res, title="(c) inputs", style=st)
        plot_reference(ax["d"], res, style=st)
        plotting.plot_path(ax["e"], res, title="(e) path", color=f"C{i}", style=st,
                           label=labels[i] if labels and len(results) > 1 else None, zoom=False)
    if zoom:
        plotting.zoom_inset(ax["e"], target=ax["f"])
        ax["f"].set_title("(f) path near the goal")
    if len(results) > 1:
        for a in ax.values():
            _dedupe_legend(a)
        key = "; ".join(f"{names[i % 3]}: {lab}" for i, lab in enumerate(labels or []))
        title = f"{title}  ({key})" if title else key
    if title:
        fig.suptitle(title, fontsize="medium")
    plotting.provenance(fig, *results)
    return fig


def plot_reference(ax, res: SimulationResult, *, style: str = "-", title: str = "(d) reference"):
    """The reference's position x_d and velocity v_d over time (fixed colours)."""
    ax.plot(res.t, res.xd, style, color="C0", label=r"$x_d$")
    ax.plot(res.t, res.vd, style, color="C1", label=r"$v_d$")
    if not any(ln.get_gid() == "pp-guide" for ln in ax.get_lines()):
        plotting.reference_line(ax)
    ax.set_ylabel(plotting.unit_label(["xd", "vd"]))
    plotting._time_axis(ax, res.t, robust=True)
    ax.legend(loc="best")
    ax.set_title(title)
    return ax


def _dedupe_legend(ax) -> None:
    """One legend entry per label (the first line drawn with it)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    seen: dict = {}
    for h, lab in zip(handles, labels):
        seen.setdefault(lab, h)
    ax.legend(list(seen.values()), list(seen), loc="best")


def paths_figure(heating: SimulationResult | list, oscillator: SimulationResult | list,
                 labels: list[str] | None = None) -> plt.Figure:
    """Two path panels: (a) with the heating function, (b) with the oscillator."""
    fig, axes = plotting.new_figure(1, 2, width=10.0, height=4.2, squeeze=False)
    all_res = []
    for ax, runs, name in zip(axes[0], (heating, oscillator), ("(a) heating function (4.4)",
                                                               "(b) damped oscillator (4.8)-(4.9)")):
        runs = runs if isinstance(runs, list) else [runs]
        for i, res in enumerate(runs):
            plotting.plot_path(ax, res, title=name, color=f"C{i}", style=("-", "--")[i % 2],
                               label=labels[i] if labels and len(runs) > 1 else None)
        if len(runs) > 1:
            _dedupe_legend(ax)
        all_res += runs
    plotting.provenance(fig, *all_res)
    return fig


# ----------------------------------------------------------------------------- 4.1-4.5: (4.2) and (4.13)

@register("4.1")
def fig_4_1(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.1: law (4.1)-(4.2) with the heating function (4.4); k = (0.5, 2, 1, 1, 50), x_d(0) = 0."""
    return behaviour_figure([run("4.2", "heating", **kw)], compact=compact)


@register("4.2")
def fig_4_2(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.2: law (4.1)-(4.2) with the oscillator (4.8)-(4.9) and the gain schedule (4.10)-(4.11)."""
    return behaviour_figure([run("4.2", "oscillator", **kw)], compact=compact)


@register("4.3")
def fig_4_3(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.3: pendulum-like law (4.13) with the heating function."""
    return behaviour_figure([run("4.13", "heating", **kw)], compact=compact)


@register("4.4")
def fig_4_4(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.4: pendulum-like law (4.13) with the oscillator."""
    return behaviour_figure([run("4.13", "oscillator", **kw)], compact=compact)


def _pose(kw: dict) -> dict:
    return {k: kw[k] for k in ("q0", "x0", "y0", "theta0") if k in kw}


@register("4.5")
def fig_4_5(**kw) -> plt.Figure:
    """Fig 4.5: paths of Figs 4.3 (a) and 4.4 (b); only the initial pose is a parameter."""
    return paths_figure(run("4.13", "heating", **_pose(kw)), run("4.13", "oscillator", **_pose(kw)))


# ----------------------------------------------------------------------------- 4.6-4.8: (4.17)

@register("4.6")
def fig_4_6(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.6: log-cos bound on e3 (4.17) with the heating function; k = (0.5, 1, 0.1, 1, 50)."""
    return behaviour_figure([run("4.17", "heating", **kw)], compact=compact)


@register("4.7")
def fig_4_7(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.7: (4.17) with the oscillator; (k1, k2, k3, kd, kn2) = (2, 2, 0.08, 1, 2)."""
    return behaviour_figure([run("4.17", "oscillator", **kw)], compact=compact)


@register("4.8")
def fig_4_8(**kw) -> plt.Figure:
    """Fig 4.8: paths of Figs 4.6 (a) and 4.7 (b)."""
    return paths_figure(run("4.17", "heating", **_pose(kw)), run("4.17", "oscillator", **_pose(kw)))


# ----------------------------------------------------------------------------- 4.9-4.11: (4.20)

@register("4.9")
def fig_4_9(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.9: constant bound rho_bar = 0.5 on e3 (4.20) with the heating function."""
    return behaviour_figure([run("4.20", "heating", **kw)], compact=compact)


@register("4.10")
def fig_4_10(compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.10: (4.20) with the oscillator; kd = 0.2 rho_bar, kn2 = 0.4 rho_bar."""
    return behaviour_figure([run("4.20", "oscillator", **kw)], compact=compact)


@register("4.11")
def fig_4_11(**kw) -> plt.Figure:
    """Fig 4.11: paths of Figs 4.9 (a) and 4.10 (b)."""
    return paths_figure(run("4.20", "heating", **_pose(kw)), run("4.20", "oscillator", **_pose(kw)))


# ----------------------------------------------------------------------------- 4.12-4.14, 4.16: (4.23)

SETTINGS = ("caption", "text")


def run_4_23(reference: str, settings: str = "caption", **kw) -> SimulationResult:
    """(4.23) with the gains of the figure caption (the pputils defaults) or of the text of section 4.4.2.

    Parameters given in ``kw`` override both.
    """
    if settings not in SETTINGS:
        raise ValueError(f"settings must be 'caption' or 'text', got {settings!r}")
    base = dict(TEXT_SETTINGS_4_23[reference]) if settings == "text" else {}
    base.update(kw)
    return run("4.23", reference, **base)


def _fig_4_23(reference: str, settings: str, kw: dict, compact: bool) -> plt.Figure:
    which = SETTINGS if settings == "both" else (settings,)
    runs = [run_4_23(reference, s, **kw) for s in which]
    return behaviour_figure(runs, labels=[f"{s} gains" for s in which], compact=compact)


@register("4.12")
def fig_4_12(settings: str = "both", compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.12: time-varying bound rho(t) on e3 (4.23) with the heating function.

    ``settings``: ``"caption"`` (k = (10, 50, 0.1, 0.8, 70)), ``"text"``
    (k = (2, 8.5, 0.2, 0.5/rho0, 50)) or ``"both"`` (overlaid: solid caption, dashed text).
    """
    return _fig_4_23("heating", settings, kw, compact)


@register("4.13")
def fig_4_13(settings: str = "both", compact: bool = False, **kw) -> plt.Figure:
    """Fig 4.13: (4.23) with the oscillator; caption (7, 15, 0.4, 0.8 rho0, 1.6 rho0), text (2, 8.5, 0.2, 0.5, 1)."""
    return _fig_4_23("oscillator", settings, kw, compact)


@register("4.14")
def fig_4_14(**kw) -> plt.Figure:
    """Fig 4.14: paths of Figs 4.12 (a) and 4.13 (b), caption (solid) and text (dashed) gains."""
    p = _pose(kw)
    return paths_figure([run_4_23("heating", s, **p) for s in SETTINGS],
                        [run_4_23("oscillator", s, **p) for s in SETTINGS],
                        labels=[f"{s} gains" for s in SETTINGS])


@register("4.16")
def fig_4_16(**kw) -> plt.Figure:
    """Fig 4.16: e3 inside +-(pi/2) rho(t) for (4.23) with the oscillator, caption (a) and text (b) gains."""
    runs = [run_4_23("oscillator", s, **kw) for s in SETTINGS]
    fig, axes = plotting.new_figure(1, 2, width=10.0, height=3.6, squeeze=False)
    for ax, res, s in zip(axes[0], runs, SETTINGS):
        plotting.plot_bound(ax, res, "e3", title=f"({'ab'[SETTINGS.index(s)]}) {s} gains")
        ax.set_xlim(0, min(10.0, float(res.t[-1])))
    plotting.provenance(fig, *runs)
    return fig


# ----------------------------------------------------------------------------- 4.15: tuned comparison

#: the bounded chapter-4 laws (registry: family "tv" with bounds)
BOUNDED = tuple(k for k, law in LAWS.items() if law.family == "tv" and law.bounds is not None)


@register("4.15")
def fig_4_15(t_show: float = 15.0, rho_bar: float | None = None, l: float | None = None, **kw) -> plt.Figure:
    """Fig 4.15: e3 and the barrier term -ln cos(e3_hat) of the three bounded laws, each tuned.

    (a) heating function, (b) oscillator. The gains are those found by
    :func:`pputils.figures.tuning.tune` (criterion and search described there); ``kw`` may
    give the initial pose ``q0`` (or ``x0, y0, theta0``; the gains are then tuned again from it).
    ``rho_bar`` (the constant bound of (4.20)) and ``l`` (the decay rate of rho(t) in (4.23))
    change the bounds while keeping the tuned gains, which is what the explorer varies.
    """
    from .tuning import tuned
    bounds = {"4.17": {}, "4.20": {"rho_bar": rho_bar}, "4.23": {"l": l}}
    fig, axes = plotting.new_figure(2, 2, width=10.0, height=3.3, squeeze=False)
    runs = []
    for row, ref in enumerate(("heating", "oscillator")):
        for j, law in enumerate(BOUNDED):
            extra = {k: v for k, v in bounds[law].items() if v is not None}
            res = run(law, ref, **_pose(kw), **{**tuned(law, ref, **_pose(kw)), **extra})
            runs.append(res)
            axes[row, 0].plot(res.t, res.e3, color=f"C{j}", label=f"({law})")
            plotting.mark_end(axes[row, 0], res, res.t, res.e3, f"C{j}")
            plotting.plot_barrier(axes[row, 1], res, "e3", label=f"({law})", color=f"C{j}")
        name = "heating function" if ref == "heating" else "oscillator"
        left, right = "abcd"[2 * row], "abcd"[2 * row + 1]
        plotting.panel(axes[row, 0], left, f"$e_3$, {name}")
        plotting.panel(axes[row, 1], right, rf"$-\ln\cos\hat e_3$, {name}")
        plotting.reference_line(axes[row, 0])
        plotting._time_axis(axes[row, 0], None, robust=True)
        axes[row, 0].set_ylabel(plotting.LABELS["e3"])
        axes[row, 1].pputils_robust = True
        for ax in axes[row]:
            ax.set_xlim(0, t_show)
            ax.legend()
    plotting.provenance(fig, *runs)
    return fig


def pose_error_at(res: SimulationResult, t: float) -> float:
    """Goal error |position| + |heading| of a run at time t (interpolated)."""
    return float(np.interp(t, res.t, res.goal_error))


def progress_table(results: list[SimulationResult], labels: list[str], times=(10.0, 20.0, 30.0, 60.0),
                   tol: float = 0.01, window: float = 10.0) -> str:
    """Largest goal error |position| + |heading| of each run over the ``window`` seconds before each of
    ``times`` (a windowed measure: these runs oscillate, so one sample says little), and the settling time."""
    from .measures import window_max
    rows = []
    for res, lab in zip(results, labels):
        row = {"run": lab}
        for t in times:
            row[f"max error {t - window:g}-{t:g} s"] = (f"{window_max(res.t, res.goal_error, t - window, t):.3f}"
                                                      if t <= res.t[-1] + 1e-9 else "-")
        ttg = res.time_to_goal(tol)
        row[f"settles (< {tol:g}) at [s]"] = f"{ttg:.1f}" if ttg is not None else f"not within {res.t[-1]:.0f} s"
        rows.append(row)
    return plotting.table(rows, list(rows[0]))


def e3_settling(res: SimulationResult, tol: float) -> str:
    """Time after which |e3| stays below ``tol`` (formatted: seconds, "0", or "not settled")."""
    above = np.flatnonzero(np.abs(res.e3) >= tol)
    if above.size == 0:
        return "0"
    return f"{res.t[above[-1]]:.2f}" if above[-1] < len(res.t) - 1 else "not settled"


def tuned_table(results: list[SimulationResult], labels: list[str]) -> str:
    """The table under Fig 4.15: e3 settling to 0.05 and 0.01, largest pose error over the last 10 s, peak inputs."""
    from .measures import tail_max
    cols = ["run", "|e3| < 0.05 after [s]", "|e3| < 0.01 after [s]", "max pose error, last 10 s", "peak |v|",
            "peak |omega|"]
    rows = [dict(zip(cols, [lab, e3_settling(res, 0.05), e3_settling(res, 0.01), f"{tail_max(res.t, res.goal_error):.3f}",
                            f"{np.max(np.abs(res.v)):.3g}", f"{np.max(np.abs(res.omega)):.3g}"]))
            for res, lab in zip(results, labels)]
    return plotting.table(rows, cols)
