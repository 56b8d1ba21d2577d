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

from pputils.kinematics import from_goal_frame
from pputils.families import FAMILIES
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


def run_control(s: Setup, t: np.ndarray, method: str, rtol: float, atol) -> np.ndarray:
    import control as ct

    f = plain_rhs(s)
    n = s.y0.size
    sys = ct.nlsys(lambda tt, x, u, params: f(tt, x), None, inputs=0, states=n, outputs=n, name="unicycle")
    resp = ct.input_output_response(sys, timepts=t, initial_state=s.y0, solve_ivp_method=method,
                                    solve_ivp_kwargs={"rtol": rtol, "atol": atol})
    return world_pose(s, np.asarray(resp.states))
