"""Closed-loop simulation of the unicycle (2.1) under any law: :func:`~pputils.simulate` and its result.

The state is the pose in the goal's frame plus the law family's own states; the law reads its
coordinates from the pose (:mod:`pputils.families`), as a robot would. The position gets a tiny
absolute tolerance (``ATOL_POS``): the polar laws' angles keep converging after the position
has. Each law has a measured integrator (``Law.integrator``), stepped as ``solve_ivp`` does
(:mod:`pputils._stepper`). A run that started gives a :class:`~pputils.SimulationResult` with a ``status``;
with ``errors="raise"`` (the default) a failure raises :class:`~pputils.SimulationError` (a bound crossing
:class:`~pputils.BoundViolation`) carrying that result in ``.result``.

Parameters
----------
law : str or Law
    A key of :data:`pputils.LAWS` or a :class:`~pputils.registry.Law`.
q0, goal : (x, y, theta)
    Start and goal pose in the world frame (m, m, rad).
reference : {"heating", "oscillator"}, optional
    Generator of a chapter-4 law (default heating).
t_final : float, optional
    Horizon (s); default the law's.
**params
    Law parameters by name.
t, err : ndarray
    Sample times (s) and an error at them (m + rad for the goal error).
tol : float
    A threshold (m + rad for the goal error).
message, coordinate, result
    Of an exception: what happened, the coordinate that crossed, the trajectory up to it.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from . import checks
from . import performance as pf
from ._stepper import Run, outcome, step
from .families import EVENTS, FAMILIES, R_MIN, closed_loop, initial_coordinates
from .kinematics import from_goal_frame, goal_error, to_goal_frame, unicycle
from .registry import LAWS, FromStart, Law, get_law, law_and_reference

__all__ = ["simulate", "SimulationResult", "SimulationError", "BoundViolation", "Setup", "prepare", "integrator",
           "INTEGRATOR", "settling_time", "first_arrival", "MAX_EVALS", "MAX_T_FINAL", "MAX_DISTANCE", "MAX_SAMPLES"]

#: integrator of a law without a measured choice (a custom law)
METHOD, RTOL, ATOL = "LSODA", 1e-8, 1e-10
#: absolute tolerance on the two position components
ATOL_POS = 1e-16
#: work budget of one run in right-hand-side evaluations, 13 times the largest figure's (23,231, law 2.19)
MAX_EVALS = 300_000
#: longest horizon (s) accepted (an hour; the thesis' longest run is 60 s)
MAX_T_FINAL = 3600.0
#: farthest start from the goal (m) accepted; the thesis' starts are within 2 m
MAX_DISTANCE = 1000.0
#: most output samples of one run
MAX_SAMPLES = checks.MAX_SAMPLES
#: statuses of a run that reached its end
SUCCESS = ("goal", "t_final", "singular")

#: Integrator per (law, reference), read from the registry entries (``Law.integrator``).
INTEGRATOR: Mapping[tuple[str, str | None], tuple[str, float, float]] = MappingProxyType({
    (key, None if ref == "none" else ref): choice
    for key, law in LAWS.items() for ref, choice in law.integrator.items()})


def integrator(law: "str | Law", reference: str | None = None) -> tuple[str, float, float]:
    """(method, rtol, atol) that :func:`~pputils.simulate` uses for ``law`` by default."""
    law, reference = law_and_reference(law, reference)
    choice = law.integrator.get(reference or "none")
    if choice is None or LAWS.get(law.key) is not law:  # a custom or modified law gets the default
        return METHOD, RTOL, ATOL
    return choice[0], choice[1], 1e-2 * choice[1]


class SimulationError(RuntimeError):
    """The integration could not continue (non-finite value, step-size collapse, work budget spent).

    ``t`` is the simulated time it happened, ``result`` the finite trajectory up to it (status "failed").
    """

    def __init__(self, message: str, t: float, result: "SimulationResult | None" = None):
        super().__init__(message)
        self.t, self.result = t, result


class BoundViolation(SimulationError):
    """A trajectory left a bound the law should guarantee; ``coordinate`` names it ("r", "gamma", "e3"...)."""

    def __init__(self, message: str, t: float, coordinate: str, result: "SimulationResult | None" = None):
        super().__init__(message, t, result)
        self.coordinate = coordinate


@dataclass(frozen=True)
class Setup:
    """Everything fixed before integration: the law, its resolved parameters, the initial state."""

    law: Law
    reference: str | None
    p: dict
    goal: tuple[float, float, float]
    q0: tuple[float, float, float]
    y0: np.ndarray
    t_final: float


def prepare(law: "str | Law", q0, goal=(0.0, 0.0, 0.0), reference: str | None = None,
            t_final: float | None = None, **params) -> Setup:
    """Resolve the parameters and check every condition on them and on the start (``ValueError``).

    The arguments' types are checked by the public entry points; here each law's ranges
    (``Law.checks``), the family's start conditions, the run limits and the bounds at t = 0.
    """
    law, reference = law_and_reference(law, reference, params)
    c0 = initial_coordinates(q0, goal)
    p = law.resolve(c0, params, reference)
    try:
        FAMILIES[law.family].start(p, c0, params)
        if law.checks:
            law.checks(p)
        if reference:
            checks.reference(reference, p)
        t_final = float(law.t_final[reference or "none"] if t_final is None else t_final)
        if t_final > MAX_T_FINAL:
            raise ValueError(f"t_final = {t_final:g} s is over the limit MAX_T_FINAL = {MAX_T_FINAL:g} s: the work "
                             "of a run grows with its horizon (the thesis' longest run is 60 s)")
        if c0["r"] > MAX_DISTANCE:
            raise ValueError(f"q0 is {c0['r']:.3g} m from the goal, over the limit MAX_DISTANCE = {MAX_DISTANCE:g} m:"
                             " the thesis' gains are tuned for starts within a few metres, and from far away the "
                             "inputs and the work of a run grow without bound")
        y0 = np.array([c0["xg"], c0["yg"], c0["thg"], *FAMILIES[law.family].aux0(p, reference)], dtype=float)
        setup = Setup(law, reference, p, tuple(goal), tuple(q0), y0, t_final)
        _check_feasible(setup)
    except ValueError as exc:
        note = _from_start_note(law.defaults[reference or "none"], params, p, q0, str(exc))
        if not note:
            raise
        raise ValueError(str(exc) + note) from None
    return setup


def _from_start_note(defaults: dict, given: dict, p: dict, q0, message: str) -> str:
    """The defaults a message involves that were computed from the start (rho0_r = 2 r(0))."""
    bounds = "strictly inside" in message
    names = [name for name, default in defaults.items() if type(default) is FromStart and name not in given
             and (re.search(rf"\b{re.escape(name)}\b", message) or (bounds and name.startswith("rho0")))]
    if not names:
        return ""
    derived = "; ".join(f"{name} = {defaults[name]!r} = {p[name]:.6g}" for name in names)
    return (f". You did not set {', '.join(names)}: its default depends on the start q0 = "  # not numpy's printer (slow)
            f"({', '.join(f'{float(v):.6g}' for v in q0)}) ({derived}); set it explicitly, or start from another pose")


def _check_feasible(s: Setup) -> None:
    if s.law.bounds is None:
        return
    coords = FAMILIES[s.law.family].coords(s, 0.0, s.y0.tolist(), True)   # not the law: undefined on a bound
    for name, (lo, hi) in s.law.bounds(0.0, s.p).items():
        value = float(coords[name])
        if not (float(lo) < value < float(hi)):
            raise ValueError(f"infeasible initial pose for law {s.law.key}: {name}(0) = {value:.6g} must lie "
                             f"strictly inside ({float(lo):.6g}, {float(hi):.6g}) {s.law.equations.get('bound', '')}")


def rhs(s: Setup) -> Callable:
    """f(t, y) of the closed loop for one state, all NaN where it is not finite (the integrator then
    rejects the step); an ArithmeticError of plain-float math counts as not finite."""
    evaluate, nan = FAMILIES[s.law.family].evaluate, np.full(s.y0.shape, np.nan)
    def f(t, y):
        y = y.tolist()  # one state on Python floats: the scalar paths of the core
        try:
            v, w, aux_rates, _ = evaluate(s, float(t), y, True)
            out = [*unicycle(y[2], v, w), *aux_rates]
        except ArithmeticError:  # where numpy would give inf or nan
            return nan.copy()
        return np.array(out, dtype=float) if all(map(math.isfinite, [*y, *out])) else nan.copy()
    return f


def settling_time(t: np.ndarray, err: np.ndarray, tol: float, interpolate: bool = True) -> float | None:
    """The time after which ``err`` stays below ``tol`` to the end (None if the last sample is not below).

    A transient pass below ``tol`` does not count.

    Parameters
    ----------
    interpolate : bool
        True: the crossing interpolated linearly between the samples around it; False: the
        first sample of the final stretch (the turtlesim log, sampled at its own steps).
    """
    if not err[-1] < tol:
        return None
    above = np.flatnonzero(err >= tol)
    if above.size == 0:
        return 0.0
    i = int(above[-1]) + 1
    if not interpolate:
        return float(t[i])
    e0, e1 = err[i - 1], err[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (e0 - tol) / (e0 - e1))


def first_arrival(t: np.ndarray, err: np.ndarray, tol: float) -> float | None:
    """First time ``err`` drops below ``tol`` (None if never), interpolated as :func:`~pputils.simulation.settling_time`."""
    idx = np.flatnonzero(err < tol)
    if not idx.size:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    e0, e1 = err[i - 1], err[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (e0 - tol) / (e0 - e1))


@dataclass
class SimulationResult:
    """Trajectory and diagnostics of one run, sampled on a uniform grid.

    Attributes
    ----------
    t, x, y, theta, v, omega : ndarray
        Time, world-frame pose and inputs.
    coords : dict of ndarray
        The law's coordinates (``r, gamma, delta``; ``e1, e2, e3, xd, vd``; ``ex, ey, dex, dey, xi``),
        also readable as attributes (``res.gamma``).
    perf, bounds : dict
        Each performance function in use (``rho``, ``rho_r``, ``rho_g``...), and (lower, upper) of
        each bounded coordinate.
    V, Vdot_claim : ndarray
        The law's Lyapunov function and the derivative the thesis claims, along the trajectory.
    status : {"goal", "t_final", "singular", "violated", "failed"}
        Why the run ended: at rest at the goal, end of the horizon, r = R_MIN (polar laws), a bound
        crossed, or the run could not continue. ``message`` says it in words, ``success`` is True
        for the first three.

    Examples
    --------
    >>> import pputils
    >>> res = pputils.simulate("3.16c", q0=(-1, -1, 0))
    >>> res.status, res.success, round(res.time_to_goal(), 2)
    ('singular', True, 0.38)
    >>> pputils.simulate("3.16c", q0=(-1, -1, 0), t_final=0.2).raise_for_status().status
    't_final'
    """

    law: str
    reference: str | None
    params: dict
    q0: tuple
    goal: tuple
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    coords: dict
    perf: dict
    bounds: dict
    V: np.ndarray
    Vdot_claim: np.ndarray
    status: str
    message: str
    nfev: int = 0
    regulates_heading: bool = True
    extra: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        """Whether the run reached its end (status goal, t_final or singular)."""
        return self.status in SUCCESS

    def raise_for_status(self) -> "SimulationResult":
        """Raise the run's :class:`~pputils.BoundViolation` or :class:`~pputils.SimulationError` unless it succeeded; else return it."""
        if self.status == "violated":
            raise BoundViolation(self.message, float(self.t[-1]), self.extra.get("coordinate", ""), self)
        if not self.success:
            raise SimulationError(self.message, float(self.t[-1]), self)
        return self

    def __getattr__(self, name: str):
        for d in ("coords", "perf"):
            table = self.__dict__.get(d, {})
            if name in table:
                return table[name]
        raise AttributeError(name)

    @property
    def goal_error(self) -> np.ndarray:
        """Distance to the goal position plus ``|heading error|`` (heading left out for the DFL laws)."""
        return goal_error(*to_goal_frame(self.x, self.y, self.theta, self.goal), self.regulates_heading)

    def time_to_goal(self, tol: float = 0.01) -> float | None:
        """Settling time of the goal error at ``tol`` (m + rad): :func:`~pputils.simulation.settling_time`."""
        return settling_time(self.t, self.goal_error, tol)

    def margins(self) -> dict:
        """Smallest distance of each bounded coordinate to its bounds, when, and whether it stayed inside."""
        out = {}
        for name, (lo, hi) in self.bounds.items():
            m = np.minimum(self.coords[name] - lo, hi - self.coords[name])
            i = int(np.argmin(m))
            out[name] = {"margin": float(m[i]), "t": float(self.t[i]), "respected": bool(np.all(m > 0))}
        return out

    def summary(self, tol: float = 0.01) -> dict:
        """The JSON summary the command line prints (plain Python values)."""
        return {
            "law": self.law, "reference": self.reference, "q0": list(self.q0), "goal": list(self.goal),
            "params": {k: v for k, v in self.params.items() if k not in ("sx", "sy")},
            "status": self.status, "message": self.message, "t_end": float(self.t[-1]),
            "final_pose": [float(self.x[-1]), float(self.y[-1]), float(self.theta[-1])],
            "final_goal_error": float(self.goal_error[-1]), "time_to_goal": self.time_to_goal(tol),
            "goal_tolerance": tol, "peak_abs_v": float(np.max(np.abs(self.v))),
            "peak_abs_omega": float(np.max(np.abs(self.omega))), "bounds": self.margins(),
        }


def simulate(law: "str | Law", q0, t_final: float | None = None, goal=(0.0, 0.0, 0.0),
             reference: str | None = None, *, method: str | None = None, rtol: float | None = None,
             atol: float | None = None, dt: float = 0.01, stop_tol: float = 1e-3, errors: str = "raise",
             on_violation: str = "raise", max_evals: int = MAX_EVALS, **params) -> SimulationResult:
    """Simulate the unicycle (2.1) under ``law`` from the pose ``q0``.

    Parameters
    ----------
    law : str or Law
        A key of :data:`pputils.LAWS` (``"3.16"``), or a :class:`~pputils.registry.Law` (:func:`~pputils.custom.custom_law`).
    q0 : (x, y, theta)
        Initial pose in the world frame (m, m, rad), at most :data:`~pputils.simulation.MAX_DISTANCE` from the goal.
    t_final : float, optional
        Simulated time (s), at most :data:`~pputils.simulation.MAX_T_FINAL`; default the law's main thesis figure's.
    goal : (x_d, y_d, theta_d)
        Goal pose; the law is applied in the goal's frame.
    reference : {"heating", "oscillator"}, optional
        Generator of a chapter-4 law, (4.4) or (4.8)-(4.9); default heating.
    method, rtol, atol : optional
        ``solve_ivp`` method and tolerances; each left out takes the law's measured choice (:func:`~pputils.simulation.integrator`).
    dt : float
        Output sampling step (s); t_final/dt is at most :data:`~pputils.simulation.MAX_SAMPLES`.
    stop_tol : float
        The run stops at rest at the goal: goal error and ``|v| + |omega|`` below ``stop_tol`` (DFL: position and ``|v|``).
    errors : {"raise", "return"}
        What a failed run or a bound crossing does: raise (:class:`~pputils.SimulationError`, :class:`~pputils.BoundViolation`,
        with the trajectory in ``.result``), or return the result with its status.
    on_violation : {"raise", "return"}
        The same for a bound crossing alone.
    max_evals : int
        Work budget: right-hand-side evaluations (default :data:`~pputils.simulation.MAX_EVALS`).
    **params
        Law parameters by name (``k1``, ``rho0_r``...; ``pputils.LAWS[key].parameters(q0)`` lists them).

    Returns
    -------
    SimulationResult
        Finite arrays only.

    Raises
    ------
    ValueError
        A bad argument, an unknown law or parameter, a parameter out of its range, an infeasible start.

    Examples
    --------
    >>> import pputils
    >>> res = pputils.simulate("3.16", q0=(-1, -1, 0))
    >>> res.status, len(res.t), res.message
    ('singular', 45, 'stopped at r = 1e-12 (polar coordinates singular) at t = 0.435623 s')
    >>> pputils.simulate("3.5", (-1, -1, 0), k3=0.5)
    Traceback (most recent call last):
        ...
    ValueError: k3 = 0.5 must be >= 1: (3.6) is non-positive only for k3 >= 1
    >>> res = pputils.simulate("3.16", (-1, -1, 0), max_evals=100, errors="return")
    >>> res.status, res.success, res.message[:26]
    ('failed', False, 'law 3.16: the run stalled:')
    """
    law = get_law(law)
    q0, goal = checks.pose(q0, "q0"), checks.pose(goal, "goal")
    t_final, rtol, atol = (checks.optional_positive(v, n) for v, n in ((t_final, "t_final"), (rtol, "rtol"),
                                                                        (atol, "atol")))
    dt, stop_tol = checks.positive(dt, "dt"), checks.positive(stop_tol, "stop_tol")
    max_evals = checks.count(max_evals, "max_evals", "right-hand-side evaluations")
    for name, value in (("errors", errors), ("on_violation", on_violation)):
        if value not in ("raise", "return"):
            raise ValueError(f"{name} must be 'raise' or 'return', got {value!r}")
    s = prepare(law, q0, goal, reference, t_final, **checks.params(params, f"(law {law.key})"))
    checks.sample_count(s.t_final, dt)
    chosen = integrator(s.law, s.reference)
    method = chosen[0] if method is None else method
    rtol, atol = chosen[1] if rtol is None else rtol, chosen[2] if atol is None else atol
    f = rhs(s)
    if not np.all(np.isfinite(f(0.0, s.y0.copy()))):
        raise SimulationError(f"law {s.law.key} gives a non-finite input at t = 0 from q0 = {s.q0}", 0.0)
    at, names, signs, events = _events(s, stop_tol)
    atol_vec = np.full(s.y0.shape, float(atol))
    atol_vec[:2] = min(ATOL_POS, atol)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # non-finite values are checked
        run = step(f, s.y0, s.t_final, method, rtol, atol_vec, signs, events, at, max_evals, dt)
    facts = {"law": s.law.key, "t_final": s.t_final, "stop_tol": stop_tol, "r_min": R_MIN, "max_evals": max_evals,
             "n_steps": run.n_steps, "n_eval": run.n_eval, "t_fail": run.t_fail, "t": run.t_end,
             "eq": (" " + s.law.equations["bound"]) if "bound" in s.law.equations else ""}
    res, t_event, coordinate = _finish(s, run, names, at, dt, facts)
    res.extra.update({"method": method if isinstance(method, str) else method.__name__, "rtol": float(rtol),
                      "atol": float(atol), "n_eval": run.n_eval, "n_steps": run.n_steps, "coordinate": coordinate})
    if run.switched:
        res.extra["switched"] = run.switched
        res.message += f" ({run.switched})"
    if res.success or errors == "return" or (res.status == "violated" and on_violation == "return"):
        return res
    if res.status == "violated":
        raise BoundViolation(res.message, t_event, coordinate, res)
    raise SimulationError(res.message, t_event, res)


def _events(s: Setup, stop_tol: float) -> tuple[Callable, list, Callable, list]:
    """``at(t, y) -> (v, omega, margins)`` (cached: once for all the events of a step), the names of the
    stop events, ``signs(t, y)`` (each event's sign, the law evaluated only near the goal) and the events."""
    cache, coords_of, heading = {}, FAMILIES[s.law.family].coords, s.law.regulates_heading

    def margins(t, y, c=None) -> dict:  # from the coordinates alone: no law evaluated
        c = c if c is not None else coords_of(s, float(t), y.tolist(), True)
        return {name: min(float(c[name]) - float(lo), float(hi) - float(c[name]))
                for name, (lo, hi) in (s.law.bounds(t, s.p).items() if s.law.bounds is not None else ())}

    def at(t, y) -> tuple:
        if cache.get("key") != (key := (t, y.tobytes())):
            v, w, _, c = closed_loop(s, t, y)
            cache["key"], cache["val"] = key, (v, w, margins(t, y, c))
        return cache["val"]

    def goal(t, y):  # < 0 at the goal within stop_tol and at rest (DFL: speed only)
        v, w = at(t, y)[:2]
        err = goal_error(float(y[0]), float(y[1]), float(y[2]), heading) - stop_tol
        return max(err, (abs(v) + abs(w) if heading else abs(v)) - stop_tol)
    own, bounded, bounds = [EVENTS[n] for n in FAMILIES[s.law.family].events], list(margins(0.0, s.y0)), s.law.bounds

    def signs(t, y) -> list:  # after every step: the margins of margins() without a dict (a step's cost)
        q = y.tolist()
        err = goal_error(q[0], q[1], q[2], heading) - stop_tol
        out = [err if err > 0 else goal(t, y), *[ev(t, q) for ev in own]]
        if bounded:
            c, b = coords_of(s, float(t), q, True), bounds(t, s.p)
            out += [min(float(c[n]) - float(b[n][0]), float(b[n][1]) - float(c[n])) for n in bounded]
        return out
    events = [goal, *own, *(lambda t, y, b=b: at(t, y)[2][b] for b in bounded)]
    return at, ["goal", *FAMILIES[s.law.family].events, *("bound:" + b for b in bounded)], signs, events


def _finish(s: Setup, run: Run, names: list, at: Callable, dt: float, facts: dict):
    """The result of a finished run, its outcome looked up in :data:`pputils._stepper.OUTCOMES`:
    (result, time of the event, bounded coordinate involved or "")."""
    name, t_event, coordinate, drop_last = "t_final", run.t_end, "", False
    if run.failure in ("budget", "pace"):
        facts.update(cause=_likely_cause(s, run), pace=100 * facts["max_evals"])
        name, t_event = run.failure, run.t_fail
    elif run.failure is not None:
        name, t_event = run.failure, run.t_fail
        facts["largest"] = _largest(s)
        pressed = _pressed_bound(s, run, at)
        if pressed is not None:
            coordinate, facts["lo"], facts["hi"] = pressed
            facts.update(name=coordinate, why=outcome(run.failure, **facts)[1])
            name, t_event = "pressed", run.t_end
    elif run.event is not None:
        name = names[run.event]
        if name.startswith("bound:"):
            coordinate = name[6:]
            lo, hi = s.law.bounds(run.t_end, s.p)[coordinate]
            facts.update(name=coordinate, lo=float(lo), hi=float(hi))
            name, drop_last = "bound", True
    status, message = outcome(name, **facts)
    res, t_bad = sample(s, run, dt, status, message, drop_last)
    if t_bad is not None and run.failure is None:
        res.status, res.message = outcome("nonfinite_sample", law=s.law.key, t_fail=t_bad,
                                          kept="; the result holds the trajectory before it")
        t_event, coordinate = t_bad, ""
    return res, t_event, coordinate


def _pressed_bound(s: Setup, run: Run, at: Callable) -> tuple[str, float, float] | None:
    """The bound the last finite state of a failed run is pressed against (margin < 1e-6 of its width)."""
    if s.law.bounds is None:
        return None
    try:
        margins = at(run.t_end, np.asarray(run.y_end, dtype=float))[2]
    except ArithmeticError:
        return None
    for name, (lo, hi) in s.law.bounds(run.t_end, s.p).items():
        if margins.get(name, math.inf) < 1e-6 * (float(hi) - float(lo)):
            return name, float(lo), float(hi)
    return None


def _largest(s: Setup) -> str:
    """`` (largest parameter: k2 = 1e+200)`` for the messages of a stiff run."""
    big = max(((k, v) for k, v in s.p.items() if k not in ("sx", "sy")), key=lambda kv: abs(kv[1]), default=None)
    return f" (largest parameter: {big[0]} = {big[1]:.3g})" if big is not None else ""


def _likely_cause(s: Setup, run: Run) -> str:
    h = float(run.ts[-1] - run.ts[-2]) if len(run.ts) > 1 else 0.0
    if run.t_end < 0.5 * s.t_final and h < 1e-4 * s.t_final:
        return (f"the step size fell to {h:.3g} s: the closed loop is stiff, most likely a gain is too large"
                f"{_largest(s)}, or the pose is pressed against a barrier")
    return (f"the horizon t_final = {s.t_final:g} s is long for this law at these settings{_largest(s)}; "
            "shorten it or raise max_evals")


def sample(s: Setup, run, dt: float, status: str, message: str,
           drop_last: bool = False) -> tuple[SimulationResult, float | None]:
    """A run's trajectory on the grid t = k dt (plus its end time), cut before its first non-finite
    sample, and the time of that sample (None if all are finite). ``run`` needs ``ts``, ``t_end``,
    ``y_end`` and ``samples(t)``; ``drop_last`` drops a non-finite last sample silently (a barrier
    function exactly at its bound)."""
    t_end = run.t_end
    n = int(math.floor(t_end / dt + 1e-9))
    t = np.arange(n + 1) * dt
    if t[-1] < t_end - 1e-12:
        t = np.append(t, t_end)
    Y = run.samples(t) if len(run.ts) > 1 else np.asarray(run.y_end, dtype=float)[:, None]
    Y[:, -1] = run.y_end
    law, p = s.law, s.p
    fam = FAMILIES[law.family]
    with np.errstate(all="ignore"):
        v, w, _, coords = closed_loop(s, t, Y)
        v, w = (np.broadcast_to(a, t.shape).astype(float) for a in (v, w))
        coords = {k: np.broadcast_to(np.asarray(val, dtype=float), t.shape).copy() for k, val in coords.items()}
        V, Vc = (np.broadcast_to(np.asarray(fn(t, *(coords[a] for a in args), p), dtype=float), t.shape)
                 for fn, args in ((law.lyapunov, fam.lyapunov_args), (law.vdot_claim, fam.claim_args)))
        perf = {name: pf.rho(t, p["rho0" + sfx], p["rho_inf" + sfx], p["l" + sfx])
                for name, sfx in (("rho", ""), ("rho_r", "_r"), ("rho_g", "_g")) if "rho0" + sfx in p}
        if "rho_bar" in p:
            perf["rho_bar"] = np.full_like(t, p["rho_bar"])
        bounds = {name: (np.broadcast_to(lo, t.shape).astype(float), np.broadcast_to(hi, t.shape).astype(float))
                  for name, (lo, hi) in (law.bounds(t, p).items() if law.bounds is not None else ())}
        x, y, theta = from_goal_frame(Y[0], Y[1], Y[2], s.goal)
    ok = np.logical_and.reduce([np.isfinite(a).all(axis=0) if a.ndim == 2 else np.isfinite(a)
                                for a in (Y, v, w, V, Vc, *coords.values())])
    keep, t_bad = t.size, None
    if not ok.all():
        keep = int(np.argmin(ok))
        if not (drop_last and keep == t.size - 1):
            t_bad = float(t[keep])
    if keep == 0:
        raise SimulationError(outcome("nonfinite_sample", law=law.key, t_fail=t_bad, kept="")[1], t_bad)
    cut = slice(0, keep)
    res = SimulationResult(
        law=law.key, reference=s.reference, params=dict(p), q0=s.q0, goal=s.goal, t=t[cut], x=x[cut], y=y[cut],
        theta=theta[cut], v=v[cut], omega=w[cut], coords={k: a[cut] for k, a in coords.items()},
        perf={k: a[cut] for k, a in perf.items()}, bounds={k: (lo[cut], hi[cut]) for k, (lo, hi) in bounds.items()},
        V=np.array(V[cut], dtype=float), Vdot_claim=np.array(Vc[cut], dtype=float), status=status, message=message,
        nfev=getattr(run, "nfev", 0), regulates_heading=law.regulates_heading)
    return res, t_bad
