"""The stepping loop behind :func:`pputils.simulate`, and the table of the ways a run ends.

:func:`step` advances a ``scipy.integrate`` solver exactly as ``solve_ivp(t_eval=..., events=...)``
does (the same calls in the same order, so the same numbers; a test pins it) and
adds, after every accepted step, a check that the state and the inputs are finite and a work
budget. A non-finite value is an evaluation whose result is not finite, or one that raised an
:class:`ArithmeticError` (ZeroDivisionError, OverflowError: where numpy would give inf or nan);
any other exception propagates.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, OdeSolver, Radau
from scipy.optimize import brentq

#: ``solve_ivp`` method names and the solver classes they stand for
METHODS = {"RK23": RK23, "RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF, "LSODA": LSODA}
_EXPLICIT = (RK23, RK45, DOP853)
_EPS = np.finfo(float).eps  # event times are located to 4 EPS, as solve_ivp does

#: Every way a run ends, its name -> (status of the result, message). The messages are formatted with
#: the run's facts (law, t, t_final, the bound, the budget...) by :func:`outcome`.
OUTCOMES = {
    "t_final": ("t_final", "reached t_final = {t_final:g} s"),
    "goal": ("goal", "at rest at the goal within {stop_tol:g} at t = {t:.6g} s"),
    "singular": ("singular", "stopped at r = {r_min:g} (polar coordinates singular) at t = {t:.6g} s"),
    "bound": ("violated", "law {law}: {name} reached its bound ({lo:.6g}, {hi:.6g}) at t = {t:.6g} s{eq}"),
    "pressed": ("violated", "law {law}: {name} reached its bound ({lo:.6g}, {hi:.6g}) at t = {t:.6g} s{eq}; the law "
                "is not defined past it, so the integration stopped there ({why})"),
    "budget": ("failed", "law {law}: work budget of max_evals = {max_evals} right-hand-side evaluations spent at "
               "t = {t_fail:.6g} s of t_final = {t_final:g} s ({n_steps} steps): {cause}"),
    "pace": ("failed", "law {law}: the run stalled: {n_eval} right-hand-side evaluations reached only "
             "t = {t_fail:.3g} s of t_final = {t_final:g} s, a pace that would need over {pace:.0e} (the budget "
             "max_evals is {max_evals}): {cause}"),
    "collapse": ("failed", "law {law}: integration stopped at t = {t_fail:.6g} s (the step size collapsed): the state "
                 "is at a singular point or a barrier, or the closed loop is stiff there, most likely a gain is too "
                 "large{largest}"),
    "nonfinite": ("failed", "law {law}: the state or the input became non-finite between t = {t:.6g} s and "
                  "{t_fail:.6g} s; the last finite state is at t = {t:.6g} s"),
    "nonfinite_sample": ("failed", "law {law}: non-finite value (input, coordinate or Lyapunov function V) at "
                         "t = {t_fail:.6g} s{kept}"),
}


def outcome(kind: str, **facts) -> tuple[str, str]:
    """(status, message) of the outcome ``kind`` of :data:`OUTCOMES`."""
    status, text = OUTCOMES[kind]
    return status, text.format(**facts)


@dataclass
class Run:
    """What :func:`step` did: the accepted steps, why it stopped, and the work it took."""

    ts: list
    y_out: list                  # the states at the output times k dt, one array per step that has some
    y_end: np.ndarray
    event: int | None = None     # index of the terminal event that stopped the run
    failure: str | None = None   # "nonfinite", "collapse", "budget" or "pace" (keys of OUTCOMES)
    t_fail: float = math.nan
    n_eval: int = 0              # right-hand-side evaluations, Jacobians included
    n_steps: int = 0             # accepted steps
    nfev: int = 0                # the solver's own count (what solve_ivp reports)
    switched: str = ""           # set when an implicit solver accepted a non-finite step

    @property
    def t_end(self) -> float:
        return float(self.ts[-1])

    def samples(self, t: np.ndarray) -> np.ndarray:
        """The states at the output times ``t``; the last state at those the run did not reach."""
        return np.hstack([*self.y_out, np.repeat(self.y_end[:, None], t.size, axis=1)])[:, :t.size]


def step(f: Callable, y0: np.ndarray, t_final: float, method, rtol: float, atol, signs: Callable,
         events: list, inputs: Callable, max_evals: int, dt: float) -> Run:
    """Integrate y' = f(t, y) from t = 0 to ``t_final`` as ``solve_ivp`` does, checking every step.

    ``f`` is all NaN where the closed loop is not finite. ``events``: terminal events ``g(t, y)``,
    direction -1 (``solve_ivp``'s convention), whose zero brentq locates; ``signs(t, y)``, a list
    of the same signs and cheaper, is tested after every step. ``inputs(t, y)`` gives the
    law's (v, omega); the state is kept at the output times k ``dt``. Explicit methods reject a step with a non-finite derivative; LSODA, BDF and
    Radau may accept one: after a step that met a non-finite value their inputs are checked, and
    if they are not finite the step is dropped and the run goes on from the last state with DOP853
    (``Run.switched`` says so; so does the result's message). Over ``max_evals`` evaluations the
    run ends ("budget"), as does, once a twentieth is spent, a pace needing over 100 budgets ("pace").
    """
    work = {"n": 0, "nonfinite": False}

    def fun(t, y):
        work["n"] += 1
        out = f(t, y)
        work["nonfinite"] = work["nonfinite"] or out[0] != out[0]  # f is all NaN where not finite
        return out

    cls = METHODS.get(method, method) if isinstance(method, str) else method
    if isinstance(cls, str) or not (isinstance(cls, type) and issubclass(cls, OdeSolver)):
        raise ValueError(f"method must be one of {', '.join(METHODS)} (or an OdeSolver class), got {method!r}")
    solver = cls(fun, 0.0, y0, t_final, rtol=rtol, atol=atol)
    run, k, alt = Run(ts=[0.0], y_out=[], y_end=y0), 0, cls in (BDF, LSODA)  # alt: a tie goes to the later step
    g = signs(0.0, y0)
    y_prev = y0
    while True:
        work["nonfinite"] = False
        try:
            solver.step()
            stepped = True
        except (ValueError, np.linalg.LinAlgError):  # an implicit solver factorising a non-finite Jacobian
            if not work["nonfinite"]:
                raise
            stepped = False
        run.n_eval, run.nfev = work["n"], int(solver.nfev)
        if stepped and solver.status == "failed":
            run.failure, run.t_fail = "collapse", float(solver.t)
            return run
        t_old, t, y = (solver.t_old, solver.t, solver.y) if stepped else (run.ts[-1], float(solver.t), None)
        # explicit methods reject a step whose new derivative is not finite; the others are checked
        if y is None or (cls not in _EXPLICIT and not (all(map(math.isfinite, y.tolist())) and (
                not work["nonfinite"] or _finite_inputs(inputs, t, y)))):
            if cls in _EXPLICIT or run.switched or not _finite_inputs(inputs, t_old, y_prev):
                run.failure, run.t_fail = "nonfinite", float(t)
                return run
            run.switched = (f"{cls.__name__} accepted a non-finite step at t = {t:.6g} s; "
                            f"continued with DOP853 from t = {t_old:.6g} s")
            cls = DOP853
            solver = DOP853(fun, t_old, y_prev, t_final, rtol=rtol, atol=atol)
            continue
        run.n_steps += 1
        sol, g_new = None, signs(t, y)
        active = [i for i, (a, b) in enumerate(zip(g, g_new)) if a >= 0 and b <= 0]  # direction -1 crossings
        if active:
            sol = solver.dense_output()
            roots = np.asarray([brentq(lambda tt, ev=events[i]: ev(tt, sol(tt)), t_old, t,
                                       xtol=4 * _EPS, rtol=4 * _EPS) for i in active])
            first = int(np.argsort(roots)[0])  # every event is terminal: the earliest stops the run
            run.event, t = int(active[first]), float(roots[first])
            y = sol(t)
        g, out = g_new, []
        while (tk := k * dt) < t or tk == t and not alt:  # the output times in this step, as OdeSolution picks
            out.append(tk)
            k += 1
        if out:
            run.y_out.append((sol or solver.dense_output())(np.array(out)))
        run.ts += [] if run.ts[-1] == t else [t]  # an event at the step's start adds no time
        run.y_end, y_prev = y, solver.y
        run.n_eval, run.nfev = work["n"], int(solver.nfev)  # dense output may evaluate f too (DOP853)
        if run.event is not None or solver.status == "finished":
            return run
        if work["n"] > max_evals:
            run.failure, run.t_fail = "budget", float(t)
            return run
        if work["n"] > max_evals // 20 and work["n"] * t_final > 100.0 * max_evals * t:
            run.failure, run.t_fail = "pace", float(t)
            return run


def _finite_inputs(inputs: Callable, t: float, y: np.ndarray) -> bool:  # at a finite state
    try:
        return all(map(math.isfinite, map(float, inputs(t, y)[:2])))
    except ArithmeticError:
        return False
