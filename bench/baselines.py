"""The same closed loop written by hand, for the benchmark's comparisons.

``plain_rhs`` is what a reader would write from the thesis and the public pieces of
pputils (the law functions, :mod:`pputils.kinematics`, :mod:`pputils.references`): no
events, no scalar fast paths. It is integrated by ``solve_ivp`` directly and through
python-control's ``input_output_response``, with the method and tolerances that
:func:`pputils.simulate` uses, over the same time span and output grid.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from pputils.families import EVENTS, FAMILIES
from pputils.kinematics import from_goal_frame, goal_error
from pputils.simulation import Setup


def plain_rhs(s: Setup) -> Callable:
    """dy/dt of the closed loop (2.1) + law, state = goal-frame pose and the law's own states.

    The law's coordinates and inputs come from its family's row of
    :data:`pputils.families.FAMILIES`, on the numpy path (``scalar=False``); no events, no checks.
    """
    evaluate = FAMILIES[s.law.family].evaluate

    def f(t, y):
        v, w, aux, _ = evaluate(s, t, y, False)
        th = y[2]
        return np.array([v * np.cos(th), v * np.sin(th), w, *aux], dtype=float)

    return f


def world_pose(s: Setup, Y: np.ndarray) -> np.ndarray:
    """(3, T) world-frame pose from goal-frame states."""
    return np.array(from_goal_frame(Y[0], Y[1], Y[2], s.goal))


def run_solve_ivp(s: Setup, t: np.ndarray, method: str, rtol: float, atol) -> np.ndarray:
    sol = solve_ivp(plain_rhs(s), (0.0, float(t[-1])), s.y0, method=method, rtol=rtol, atol=atol, t_eval=t)
    if sol.status != 0:
        raise RuntimeError(sol.message)
    return world_pose(s, sol.y)


def stop_events(s: Setup, stop_tol: float = 1e-3) -> list[Callable]:
    """The terminal events a reader adds to stop where :func:`pputils.simulate` stops, written from
    the public pieces: at rest at the goal (its default ``stop_tol``), the family's singular point,
    each bounded coordinate at its bound ((3.5)'s ``r`` at ``rho_r``...). Each is negative past its stop."""
    family, heading = FAMILIES[s.law.family], s.law.regulates_heading

    def goal(t, y):
        v, w, _, _ = family.evaluate(s, t, y, False)
        err = goal_error(y[0], y[1], y[2], heading) - stop_tol
        return max(err, (abs(v) + abs(w) if heading else abs(v)) - stop_tol)

    def margin(name):
        def event(t, y):
            c, (lo, hi) = family.coords(s, t, y, False), s.law.bounds(t, s.p)[name]
            return min(c[name] - lo, hi - c[name])
        return event

    bounded = list(s.law.bounds(0.0, s.p)) if s.law.bounds is not None else []
    events = [goal, *(EVENTS[n] for n in family.events), *map(margin, bounded)]
    for ev in events:
        ev.terminal, ev.direction = True, -1
    return events


def run_solve_ivp_events(s: Setup, t: np.ndarray, method: str, rtol: float, atol) -> np.ndarray:
    """:func:`run_solve_ivp` with :func:`stop_events`, over the law's whole horizon: the run
    stops where the first event fires, as :func:`pputils.simulate`'s does."""
    grid = np.arange(0.0, s.t_final + 1e-12, t[1] - t[0])
    sol = solve_ivp(plain_rhs(s), (0.0, s.t_final), s.y0, method=method, rtol=rtol, atol=atol, t_eval=grid,
                    events=stop_events(s))
    if sol.status == -1:
        raise RuntimeError(sol.message)
    return world_pose(s, sol.y)


def run_control(s: Setup, t: np.ndarray, method: str, rtol: float, atol) -> np.ndarray:
    import control as ct

    f = plain_rhs(s)
    n = s.y0.size
    sys = ct.nlsys(lambda tt, x, u, params: f(tt, x), None, inputs=0, states=n, outputs=n, name="unicycle")
    resp = ct.input_output_response(sys, timepts=t, initial_state=s.y0, solve_ivp_method=method,
                                    solve_ivp_kwargs={"rtol": rtol, "atol": atol})
    return world_pose(s, np.asarray(resp.states))
