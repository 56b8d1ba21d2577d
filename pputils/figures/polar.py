"""Figures of chapters 2 and 3 (unicycle model, performance functions, polar-coordinate laws).

One function per thesis figure, registered with :func:`pputils.figures.register`; ``fig_3_10()``
returns the matplotlib Figure that the book shows as Figure 3.10.
"""
from __future__ import annotations

import functools
import math

import matplotlib.pyplot as plt
import numpy as np

from .. import checks
from .. import performance as pf
from ..simulation import SimulationResult, simulate
from . import check_law_key, check_options, diagrams, plotting, register
from .plotting import (new_figure, panel, plot_barrier, plot_bound, plot_coords, plot_inputs, plot_lyapunov,
                       plot_path, provenance, same_ylim)

__all__ = ["Q0", "initial_pose", "run", "equal_rate_gains_3_3"]

# ============================================================================= shared helpers

#: initial pose of every thesis figure of chapters 2-3 (m, m, rad)
Q0 = (-1.0, -1.0, 0.0)
#: output sampling step of the chapter 2-3 runs: the k2 = 20 laws act on a 0.05 s scale
DT = 0.002


def initial_pose(q0=Q0, x0: float | None = None, y0: float | None = None,
                 theta0: float | None = None) -> tuple[float, float, float]:
    """The initial pose ``q0`` with any of its components replaced by ``x0``, ``y0``, ``theta0``.

    Every figure function accepts these keywords, so that a slider can move one component.
    """
    x, y, th = checks.pose(q0, "q0")
    return (x if x0 is None else checks.real(x0, "x0"), y if y0 is None else checks.real(y0, "y0"),
            th if theta0 is None else checks.real(theta0, "theta0"))


def _split(q0, params: dict) -> tuple[tuple[float, float, float], dict]:
    """Separate the pose keywords (x0, y0, theta0) from the law and simulation keywords."""
    params = dict(params)
    pose = initial_pose(q0, params.pop("x0", None), params.pop("y0", None), params.pop("theta0", None))
    return pose, params


@functools.lru_cache(maxsize=128)
def _simulate_cached(law: str, q0: tuple, items: tuple, to_crossing: bool = False) -> SimulationResult:
    if to_crossing:   # explorers: a run that crosses a bound is kept up to the crossing (marked)
        return plotting.frozen(plotting.simulate_to_crossing(simulate, law, q0, **dict(items)))  # cached: read-only
    return plotting.frozen(simulate(law, q0, **dict(items)))  # cached: read-only


def run(law: str, q0=Q0, **params) -> SimulationResult:
    """:func:`pputils.simulate` with the chapter's sampling step, cached.

    The figure functions and the tables under them call this with the same arguments,
    so each simulation runs once per notebook. Accepts ``x0``, ``y0``, ``theta0``
    (see :func:`initial_pose`); do not modify the arrays of the returned result.
    """
    q0, params = _split(q0, params)
    params = check_options(params)
    params.setdefault("dt", DT)
    return _simulate_cached(check_law_key(law), q0, tuple(sorted(params.items())), plotting.crossings_shown())


def _states_inputs_path(res: SimulationResult, what: str, rerun=None) -> "plt.Figure":
    """Three panels: (a) polar coordinates, (b) inputs, (c) path (Figs 3.2, 3.6, 3.8, 3.10).

    ``rerun(**values)`` returns the run for new values: the figure can then be updated in
    place (``fig.pputils_update``), which the live explorers use.
    """
    fig, axes = new_figure(1, 3, width=10.0, height=3.4, squeeze=False)
    a, b, c = axes[0]
    panel(plot_coords(a, res), "a", f"coordinates, {what}")
    panel(plot_inputs(b, res), "b", "inputs")
    panel(plot_path(c, res), "c", "path")
    provenance(fig, res)
    if rerun is not None:
        def update(**values):
            new = rerun(**values)
            plotting.update_time_panel(a, new)
            plotting.update_time_panel(b, new)
            plotting.update_path_panel(c, new)
            plotting.update_provenance(fig, new)
            return fig
        plotting.live(fig, update)
    return fig


def _checked_M(M: float) -> float:
    M = checks.real(M, "M", eq="(2.2)")
    checks.M(M)
    return M


# ============================================================================= chapter 2

@register("2.1")
def fig_2_1(x: float = 1.6, y: float = 1.0, theta: float = 0.6) -> "plt.Figure":
    """Figure 2.1: the variables of the unicycle (2.1), drawn by :func:`pputils.figures.diagrams.unicycle_variables`."""
    fig = diagrams.unicycle_variables(x, y, theta)
    return provenance(fig, note=f"diagram: pputils.figures.diagrams.unicycle_variables(x={x:g}, y={y:g}, theta={theta:g})")


@register("2.2")
def fig_2_2(t: float = 1.0, rho0: float = 10.0, rho_inf: float = 0.1, l: float = 2.0, M: float = 0.8,
            n: int = 801) -> "plt.Figure":
    """Figure 2.2: eps/e = T_b(e/rho)/e against e at the instant ``t`` (section 2.2).

    The ratio is finite at e = 0, where it equals E = (1 + M)/(rho M), and grows without
    bound at the edges -M rho and rho of the performance domain (branch e(0) >= 0 of (2.6)).
    Thesis settings: rho0 = 10, rho_inf = 0.1, L = 2, M = 0.8; the thesis does not say at
    which instant, we take t = 1 s (rho = 1.44).

    Raises
    ------
    ValueError
        rho0 <= rho_inf, rho_inf <= 0, l <= 0, M outside (0, 1] or t < 0.
    """
    checks.performance({"rho0": rho0, "rho_inf": rho_inf, "l": l})
    M = _checked_M(M)
    if not (math.isfinite(t) and t >= 0):
        raise ValueError(f"t = {t!r} must be a finite time >= 0")
    rh = float(pf.rho(t, rho0, rho_inf, l))
    E = float(pf.E_limit(rh, M))
    e = np.linspace(-M * rh, rh, int(n))[1:-1]
    ratio = pf.eps_over_e(e, rh, M)
    fig, axes = new_figure(1, 1, width=6.0, height=3.6, squeeze=False)
    ax = axes[0, 0]
    ax.plot(e, ratio, color="C0", label=r"$\varepsilon/e = T_b(e/\rho)/e$")
    ax.plot([0.0], [E], "o", color="C3", zorder=5, label=rf"$E = (1+M)/(\rho M) = {E:.3g}$")
    ax.axhline(E, color="C3", lw=0.7, ls=":")
    for edge, name in ((-M * rh, r"$-M\rho$"), (rh, r"$\rho$")):
        ax.axvline(edge, color="0.4", ls="--", lw=0.9)
        ax.text(edge, 4.6 * E, name, ha="center", va="bottom", fontsize=10, color="0.3")
    ax.set_ylim(0.0, 4.5 * E)
    ax.set_xlim(-M * rh * 1.15, rh * 1.1)
    ax.set_xlabel(r"$e$ [m]")
    ax.set_ylabel(r"$\varepsilon / e$ [1/m]")
    ax.set_title(rf"$t = {t:g}$ s, $\rho(t) = {rh:.3g}$, $M = {M:g}$")
    ax.legend(loc="upper center")
    return provenance(fig, note=f"T_b of (2.6) at t={t:g}: rho0={rho0:g}, rho_inf={rho_inf:g}, l={l:g}, M={M:g}")


def run_2_3(q0=Q0, **params) -> SimulationResult:
    """The run of Fig. 2.3: DFL with prescribed performance on x and y (2.19), pputils' default gains."""
    return run("2.19", q0, **params)


@register("2.3")
def fig_2_3(q0=Q0, **params) -> "plt.Figure":
    """Figure 2.3 (a-c): law (2.19); (a) x and y converge, (b) x and (c) y inside their bounds (2.2).

    Keywords: the parameters of law 2.19 (kd1, kd2, keps1, keps2, rho0, rho_inf, l, M, xi0),
    ``x0``, ``y0``, ``theta0``, ``t_final``.
    """
    res = run_2_3(q0, **params)
    fig, axes = new_figure(1, 3, width=10.0, height=3.4, squeeze=False)
    a, b, c = axes[0]
    a.plot(res.t, res.x, color="C0", label=r"$x$")
    a.plot(res.t, res.y, color="C1", label=r"$y$")
    plotting.reference_line(a)
    plotting._time_axis(a, res.t, robust=True)
    a.set_ylabel(plotting.unit_label(["x", "y"]))
    a.legend()
    panel(a, "a", "x and y converge")
    panel(plot_bound(b, res, "ex"), "b", "x inside its bounds")
    panel(plot_bound(c, res, "ey"), "c", "y inside its bounds")
    return provenance(fig, res)


# ============================================================================= chapter 3

@register("3.1")
def fig_3_1(x: float = -1.5, y: float = -1.0, theta: float = -0.3) -> "plt.Figure":
    """Figure 3.1: the polar coordinates (3.1), drawn by :func:`pputils.figures.diagrams.polar_coordinates`."""
    fig = diagrams.polar_coordinates(x, y, theta)
    return provenance(fig, note=f"diagram: pputils.figures.diagrams.polar_coordinates(x={x:g}, y={y:g}, theta={theta:g})")


def run_3_2(q0=Q0, **params) -> SimulationResult:
    """The run of Fig. 3.2: law (3.3), k = (1, 3, 2)."""
    return run("3.3", q0, **params)


@register("3.2")
def fig_3_2(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.2: law (3.3) of Aicardi et al.; coordinates, inputs and path.

    Keywords: k1, k2, k3, ``x0``, ``y0``, ``theta0``, ``t_final``.
    """
    return _states_inputs_path(run_3_2(q0, **params), "law (3.3)", lambda q0=q0, **kw: run_3_2(q0, **kw))


def run_3_3(q0=Q0, **params) -> SimulationResult:
    """The run of Figs 3.3-3.4: law (3.5), k = (0.02, 20, 2); bound on r as in Fig. 3.10 (our choice)."""
    return run("3.5", q0, **params)


@register("3.3")
def fig_3_3(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.3 (a-d): law (3.5); (a) polar coordinates, (b) v, (c) omega, (d) path.

    Keywords: k1, k2, k3, rho0, rho_inf, l, M, ``x0``, ``y0``, ``theta0``, ``t_final``.
    """
    res = run_3_3(q0, **params)
    fig, axes = new_figure(2, 2, width=9.5, height=3.1, squeeze=False)
    (a, b), (c, d) = axes
    panel(plot_coords(a, res), "a", "polar coordinates")
    panel(plot_coords(b, res, ["v"], title=""), "b", "driving velocity $v$")
    panel(plot_coords(c, res, ["omega"], title=""), "c", r"steering velocity $\omega$")
    panel(plot_path(d, res), "d", "path")
    return provenance(fig, res)


@register("3.4")
def fig_3_4(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.4: r of Fig. 3.3 inside its performance bounds (-M rho, rho). Keywords as :func:`fig_3_3`."""
    res = run_3_3(q0, **params)
    fig, axes = new_figure(1, 1, width=6.5, height=3.4, squeeze=False)
    plot_bound(axes[0, 0], res, "r", title=r"$r$ inside $(-M\rho(t), \rho(t))$")
    return provenance(fig, res)


_GAINS = ("k1", "k2", "k3")


def run_3_5(q0=Q0, **params) -> tuple[SimulationResult, SimulationResult]:
    """The two runs of Fig. 3.5: law (3.3) and law (3.5) with the same gains, k = (3, 20, 5).

    The gains go to both laws; the bound parameters (rho0, rho_inf, l, M) only to (3.5).
    """
    q0, params = _split(q0, params)
    params = {"k1": 3.0, "k2": 20.0, "k3": 5.0, **params}
    shared = {k: v for k, v in params.items() if k in _GAINS or k in ("t_final", "dt")}
    return run("3.3", q0, **shared), run("3.5", q0, **params)


@register("3.5")
def fig_3_5(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.5 (a-d): law (3.3) against law (3.5) with equal gains; coordinates (a, b) and paths (c, d).

    Keywords: k1, k2, k3 (both laws), rho0, rho_inf, l, M (law 3.5), ``x0``, ``y0``, ``theta0``.
    """
    orig, pp = run_3_5(q0, **params)
    fig, axes = new_figure(2, 2, width=9.5, height=3.2, squeeze=False)
    (a, b), (c, d) = axes
    panel(plot_coords(a, orig), "a", "coordinates, original law (3.3)")
    panel(plot_coords(b, pp), "b", "coordinates, PP on $r$ (3.5)")
    t_end = max(orig.t[-1], pp.t[-1])
    for ax in (a, b):
        ax.set_xlim(0.0, t_end)
    same_ylim(a, b)
    panel(plot_path(c, orig), "c", "path, original law (3.3)")
    panel(plot_path(d, pp, color="C1"), "d", "path, PP on $r$ (3.5)")
    return provenance(fig, orig, pp)


def run_3_6(q0=Q0, **params) -> SimulationResult:
    """The run of Figs 3.6-3.7: log-cos barrier on gamma (3.9), k = (1, 3, 2)."""
    return run("3.9", q0, **params)


@register("3.6")
def fig_3_6(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.6: law (3.9); coordinates, inputs and path. Keywords: k1, k2, k3, ``x0``, ``y0``, ``theta0``."""
    return _states_inputs_path(run_3_6(q0, **params), "law (3.9)", lambda q0=q0, **kw: run_3_6(q0, **kw))


@register("3.7")
def fig_3_7(q0=Q0, **params) -> "plt.Figure":
    """Figure 3.7: gamma of Fig. 3.6 never leaves (-pi/2, pi/2). Keywords as :func:`fig_3_6`."""
    res = run_3_6(q0, **params)
    fig, axes = new_figure(1, 1, width=6.5, height=3.4, squeeze=False)
    plot_bound(axes[0, 0], res, "gamma", title=r"$\gamma$ inside $(-\pi/2, \pi/2)$")
    return provenance(fig, res)


def run_3_8(q0=Q0, corrected: bool = True, **params) -> SimulationResult:
    """The run of Figs 3.8-3.9: law 3.13c, the one the thesis' derivation gives (``corrected=False``:
    (3.13) as printed, which does not regulate the heading), k = (1, 0.05, 7)."""
    return run("3.13c" if corrected else "3.13", q0, **params)


@register("3.8")
def fig_3_8(q0=Q0, corrected: bool = True, **params) -> "plt.Figure":
    """Figure 3.8: time-varying bound on gamma, law 3.13c (the derivation's law); coordinates, inputs, path.

    Only the derivation's law behaves as the thesis describes Fig. 3.8, so the numbered
    figure uses it; ``corrected=False`` draws (3.13) as printed (shown beside it, unnumbered,
    by :func:`fig_3_8c`). Keywords: k1, k2, k3, rho0, rho_inf, l, ``x0``, ``y0``, ``theta0``, ``t_final``.
    """
    res = run_3_8(q0, corrected, **params)
    return _states_inputs_path(res, "law (3.13c)" if corrected else "law (3.13) as printed",
                               lambda q0=q0, corrected=corrected, **kw: run_3_8(q0, corrected, **kw))


@register("3.9")
def fig_3_9(q0=Q0, corrected: bool = True, **params) -> "plt.Figure":
    """Figure 3.9 (a-b): (a) -ln cos(gamma/rho) over time, (b) gamma inside +-(pi/2) rho(t). Keywords as 3.8."""
    res = run_3_8(q0, corrected, **params)
    fig, axes = new_figure(1, 2, width=10.0, height=3.3, squeeze=False)
    a, b = axes[0]
    panel(plot_barrier(a, res, "gamma"), "a", r"barrier $-\ln\cos\hat\gamma$")
    panel(plot_bound(b, res, "gamma", title=""), "b", r"$\gamma$ inside $\pm\frac{\pi}{2}\rho(t)$")
    return provenance(fig, res)


def run_3_10(q0=Q0, corrected: bool = False, **params) -> SimulationResult:
    """The run of Figs 3.10-3.11: law (3.16) as printed (or ``corrected``: 3.16c), thesis settings."""
    return run("3.16c" if corrected else "3.16", q0, **params)


@register("3.10")
def fig_3_10(q0=Q0, corrected: bool = False, **params) -> "plt.Figure":
    """Figure 3.10: bounds on r and gamma, law (3.16) as printed; coordinates, inputs, path.

    Keywords: k1, k2, k3, rho0_r, rho_inf_r, l_r, M_r, rho0_g, rho_inf_g, l_g,
    ``x0``, ``y0``, ``theta0``, ``t_final``; ``corrected=True`` uses law 3.16c.
    """
    res = run_3_10(q0, corrected, **params)
    return _states_inputs_path(res, "law (3.16)" + (" corrected" if corrected else ""),
                               lambda q0=q0, corrected=corrected, **kw: run_3_10(q0, corrected, **kw))


@register("3.11")
def fig_3_11(q0=Q0, corrected: bool = False, **params) -> "plt.Figure":
    """Figure 3.11 (a-c): (a) -ln cos(gamma/rho_g), (b) gamma and (c) r inside their bounds. Keywords as 3.10."""
    res = run_3_10(q0, corrected, **params)
    fig, axes = new_figure(1, 3, width=10.0, height=3.4, squeeze=False)
    a, b, c = axes[0]
    panel(plot_barrier(a, res, "gamma"), "a", r"barrier $-\ln\cos\hat\gamma$")
    panel(plot_bound(b, res, "gamma", title=""), "b", r"$\gamma$ inside $\pm\frac{\pi}{2}\rho_\gamma(t)$")
    panel(plot_bound(c, res, "r", title=""), "c", r"$r$ inside $(-M_r\rho_r, \rho_r)$")
    return provenance(fig, res)


# ----------------------------------------------------------------------------- Fig. 3.12

#: shape (k1, k2, k3) of the original law's gains in Fig. 3.12: that of Fig. 3.2
SHAPE_3_12 = (1.0, 3.0, 2.0)


def equal_rate_gains_3_3(target: float, q0=Q0, shape=SHAPE_3_12, tol: float = 0.01,
                         rel: float = 1e-3, max_iter: int = 8) -> dict:
    """Gains (c k1, c k2, k3) of law (3.3) with which it reaches the goal tolerance at ``target``.

    "Equal convergence rate" (Fig. 3.12) is made measurable as equal time to the goal:
    the first time the pose error (distance + |heading error|) drops below ``tol``.
    Scaling k1 and k2 by c scales the right-hand side of (3.2)-(3.3) by c, so time runs c
    times faster: the search starts from c = T(1)/target and refines c by the fixed-point
    step c <- c T(c)/target on simulated times until they agree within ``rel``.

    Raises
    ------
    ValueError
        ``target`` is not a positive time, or law (3.3) does not reach the tolerance.
    """
    if target is None or not (math.isfinite(target) and target > 0):
        raise ValueError(f"the reference run does not reach the goal tolerance {tol:g} (time to goal {target!r}), "
                         "so there is no convergence rate to match")
    k1, k2, k3 = (float(k) for k in shape)
    c = 1.0
    for _ in range(max_iter):
        res = run("3.3", q0, k1=c * k1, k2=c * k2, k3=k3)
        T = res.time_to_goal(tol)
        if T is None:
            raise ValueError(f"law 3.3 with gains {c * k1:.4g}, {c * k2:.4g}, {k3:.4g} does not reach the goal "
                             f"tolerance {tol:g} within {res.t[-1]:.3g} s")
        if abs(T - target) <= rel * target:
            break
        c *= T / target
    return {"k1": c * k1, "k2": c * k2, "k3": k3}


def run_3_12(q0=Q0, shape=SHAPE_3_12, **params) -> tuple[SimulationResult, SimulationResult]:
    """The two runs of Fig. 3.12: law (3.3) tuned by :func:`equal_rate_gains_3_3`, and law (3.16).

    ``params`` go to law (3.16) (thesis settings by default); the original law's gains
    keep the ``shape`` and are scaled so that both reach the goal tolerance at the same time.
    """
    q0, params = _split(q0, params)
    pp = run("3.16", q0, **params)
    gains = equal_rate_gains_3_3(pp.time_to_goal(), q0, shape)
    return run("3.3", q0, **gains), pp


@register("3.12")
def fig_3_12(q0=Q0, shape=SHAPE_3_12, **params) -> "plt.Figure":
    """Figure 3.12 (a-b): inputs of (a) law (3.3) and (b) law (3.16) at equal time to the goal.

    Keywords: the parameters of law 3.16, ``x0``, ``y0``, ``theta0``; ``shape`` = the
    ratio (k1, k2, k3) of the original law's gains (see :func:`equal_rate_gains_3_3`).
    """
    orig, pp = run_3_12(q0, shape, **params)
    fig, axes = new_figure(1, 2, width=10.0, height=3.4, squeeze=False)
    a, b = axes[0]
    k = orig.params
    panel(plot_inputs(a, orig), "a", f"original law (3.3), k = ({k['k1']:.3g}, {k['k2']:.3g}, {k['k3']:.3g})")
    panel(plot_inputs(b, pp), "b", "PP on $r$ and $\\gamma$ (3.16)")
    t_end = max(orig.t[-1], pp.t[-1])
    for ax in (a, b):
        ax.set_xlim(0.0, t_end)
    same_ylim(a, b)
    return provenance(fig, orig, pp)


# ----------------------------------------------------------------------------- printed vs corrected laws

def _vdot_gap(res: SimulationResult) -> np.ndarray:
    """dV/dt along the run (central differences) minus the derivative the thesis claims."""
    return np.gradient(res.V, res.t) - res.Vdot_claim


def _compare(printed: SimulationResult, corrected: SimulationResult, claim: str) -> "plt.Figure":
    fig, axes = new_figure(1, 3, width=10.0, height=3.4, squeeze=False)
    a, b, c = axes[0]
    labels = [f"{printed.law} as printed", f"{corrected.law} corrected"]
    panel(plot_lyapunov(a, printed, corrected, labels=labels), "a", "Lyapunov function $V$")
    for i, res in enumerate((printed, corrected)):
        gap = _vdot_gap(res)
        b.plot(res.t, gap, color=f"C{i}", label=labels[i])
        plotting.mark_end(b, res, res.t, gap, f"C{i}")
    plotting.reference_line(b)
    plotting._time_axis(b, None, robust=True)
    plotting.unitless(b, r"$\dot V - \dot V_{\rm claim}$ [1/s]")
    b.legend()
    panel(b, "b", rf"$\dot V$ minus the claimed {claim}")
    plot_path(c, printed, color="C0", label=labels[0], n_poses=4)
    plot_path(c, corrected, color="C1", label=labels[1], n_poses=4, style="--")
    handles, names = c.get_legend_handles_labels()
    keep = [names.index(n) for n in (*labels, "goal", "start")]
    c.legend([handles[i] for i in keep], [names[i] for i in keep], loc="best")
    panel(c, "c", "paths")
    return provenance(fig, printed, corrected)


def run_3_8c(q0=Q0, **params) -> tuple[SimulationResult, SimulationResult]:
    """Law (3.13) as printed and corrected (3.13c), thesis settings."""
    return run_3_8(q0, False, **params), run_3_8(q0, True, **params)


@register("3.8c", extra=True)
def fig_3_8c(q0=Q0, **params) -> "plt.Figure":
    """Beside Figs 3.8-3.9 (unnumbered): law (3.13) as printed against our correction 3.13c."""
    return _compare(*run_3_8c(q0, **params), "(3.14)")


def run_3_10c(q0=Q0, **params) -> tuple[SimulationResult, SimulationResult]:
    """Law (3.16) as printed and corrected (3.16c), thesis settings."""
    return run_3_10(q0, False, **params), run_3_10(q0, True, **params)


@register("3.10c", extra=True)
def fig_3_10c(q0=Q0, **params) -> "plt.Figure":
    """Beside Figs 3.10-3.11 (unnumbered): law (3.16) as printed against our correction 3.16c."""
    return _compare(*run_3_10c(q0, **params), "(3.17)")


def settling_times(res: SimulationResult, names=("r", "gamma", "delta"), tol: float = 0.01) -> dict:
    """For each coordinate, the time after which |coordinate| stays below ``tol`` (None if it does not).

    Used to compare how fast each polar coordinate converges under different laws.
    """
    out = {}
    for name in names:
        c = np.abs(res.coords[name])
        above = np.flatnonzero(c >= tol)
        out[name] = None if c[-1] >= tol else (0.0 if above.size == 0 else float(res.t[min(above[-1] + 1, c.size - 1)]))
    return out


def swing(res: SimulationResult, name: str = "gamma") -> float:
    """Largest excursion of a coordinate to the side opposite to its initial sign (0 if none)."""
    c = res.coords[name]
    return float(max(0.0, np.max(-np.sign(c[0]) * c)))
