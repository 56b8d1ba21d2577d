"""Closed-loop simulation of the true unicycle under any law of :mod:`pputils.laws`.

The state integrated is the robot's Cartesian pose (x, y, theta) in the world frame,
plus the law's own states (the DFL integrator xi, or the reference generator of
chapter 4). At every evaluation the law *reads its coordinates from the pose*, as a
robot would: polar coordinates (3.1) or the rotated error of chapter 4 are recomputed
from (x, y, theta) and the goal, never integrated.

The pose is integrated in the goal's frame (a Cartesian frame with its origin at the
goal; the kinematics (2.1) are the same in every such frame) and mapped back to the
world frame for output. The position components get a tiny absolute tolerance
(``ATOL_POS``), so that the angles computed from them stay accurate while r shrinks:
the polar laws' angles keep converging after the position has (their (gamma, delta)
dynamics do not depend on r), and a coarse tolerance would stall them at r ~ 1e-6.

Integration: the solvers of ``scipy.integrate`` (DOP853, LSODA, ...), stepped by
:func:`_integrate` exactly as ``solve_ivp`` steps them (same numbers), with a method and
tolerance per law chosen by measurement (``Law.integrator``, :data:`~pputils.simulation.INTEGRATOR`,
``python -m bench.run``): each is the fastest candidate whose trajectory stays within 3e-7
of a DOP853 rtol 1e-12 reference. DOP853 wins on most laws (smooth phases, long steps);
LSODA where a barrier phase turns stiff (3.16, 4.23 with the heating function). A
right-hand side that is not finite (a stage outside a barrier) makes the integrator shrink
the step; a bound crossing in an accepted step is caught by an event and reported with its
time. One state is evaluated on Python floats through the scalar fast paths of the law
helpers; the event functions of a step share one evaluation.

A run never returns NaN or inf and never runs without an end: every accepted step is
checked for a finite state and finite inputs (LSODA, BDF and Radau may accept a non-finite
step: it is dropped and the run goes on with DOP853 from the last finite state); the sampled
trajectory, including V, is checked too; a run has a work budget (``max_evals``, default
:data:`~pputils.simulation.MAX_EVALS`) and a stall check; a horizon, a start distance or a number of samples over
:data:`~pputils.simulation.MAX_T_FINAL`, :data:`~pputils.simulation.MAX_DISTANCE` or :data:`~pputils.simulation.MAX_SAMPLES` is refused up front. Every
failure is a :class:`SimulationError` (a :class:`BoundViolation` at a bound) with its time and
the finite trajectory up to it in ``.result``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Callable, Mapping

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, OdeSolution, OdeSolver, Radau
from scipy.optimize import brentq

from . import checks
from . import performance as pf
from . import references as refs
from .kinematics import from_goal_frame, goal_error, polar, to_goal_frame, tracking_error
from .laws import LAWS, FromStart, Law, Params, _math_error, get_law

__all__ = ["simulate", "SimulationResult", "SimulationError", "BoundViolation", "prepare", "closed_loop",
           "Family", "FAMILIES", "EVENTS", "family", "integrator", "INTEGRATOR", "settling_time",
           "MAX_EVALS", "MAX_T_FINAL", "MAX_DISTANCE", "MAX_SAMPLES"]

#: integrator settings for a law missing from :data:`~pputils.simulation.INTEGRATOR` (and for a custom law)
METHOD = "LSODA"
RTOL = 1e-8
ATOL = 1e-10

#: Integrator per (law, reference), derived from the registry entries (``Law.integrator``):
#: chosen by measurement (``python -m bench.run``, section "accuracy"): at the thesis pose
#: q0 = (-1, -1, 0), the fastest candidate among LSODA, DOP853, RK45 and Radau at rtol 1e-6 ...
#: 1e-10 (atol = rtol/100, position atol ATOL_POS) whose trajectory stays within 3e-7 (max ``|dx|``,
#: ``|dy|``, ``|dtheta|`` over the 0.01 s output grid, a factor 3 inside the 1e-6 budget) of a DOP853
#: rtol 1e-12 reference. The measured error of each choice is the last entry. LSODA rtol 1e-8,
#: the former default, was 2.3e-4 away on (2.19) and 2.4e-5 on (3.13): their choices are the
#: tighter DOP853 runs. Read-only view; edit the registry entry to change a choice.
INTEGRATOR: Mapping[tuple[str, str | None], tuple[str, float, float]] = MappingProxyType({
    (key, None if ref == "none" else ref): choice
    for key, law in LAWS.items() for ref, choice in law.integrator.items()})


def integrator(law: "str | Law", reference: str | None = None) -> tuple[str, float, float]:
    """(method, rtol, atol) that :func:`~pputils.simulate` uses for ``law`` by default (see :data:`~pputils.simulation.INTEGRATOR`).

    Parameters
    ----------
    law : str or Law
        Law key or :class:`~pputils.Law`.
    reference : str, optional
        Generator of a chapter-4 law (default heating).

    Returns
    -------
    tuple
        (method, rtol, atol) for ``solve_ivp``.
    """
    law = get_law(law)
    reference = (reference or law.references[0]) if law.references != ("none",) else "none"
    choice = law.integrator.get(reference)
    if choice is None or LAWS.get(law.key) is not law:  # a custom or modified law gets the default
        return METHOD, RTOL, ATOL
    return choice[0], choice[1], 1e-2 * choice[1]
#: absolute tolerance on the two position components (see the module docstring)
ATOL_POS = 1e-16
#: distance below which polar coordinates are treated as singular (3.1)
R_MIN = 1e-12

# Work and size limits of one run. The thesis' runs are 3-60 s long and start within 2 m of
# the goal. Measured work (right-hand-side evaluations): the largest of any figure of the book
# is 23,231 (Fig. of law 2.19, DOP853 at rtol 1e-10), of the thesis runs from other poses
# ~28,000 (2.19 again), of the property tests' random gains ~106,000 (2.19 with slow gains).
# MAX_EVALS is 13 times the largest figure and takes ~4-9 s of CPU when spent.
#: work budget of one :func:`pputils.simulate` run: right-hand-side evaluations (Jacobians included)
MAX_EVALS = 300_000
#: longest horizon (s) accepted up front (an hour of robot time; the thesis' longest run is 60 s)
MAX_T_FINAL = 3600.0
#: farthest start from the goal (m) accepted up front (the thesis' starts are within 2 m, turtlesim's
#: window is 11 m wide); beyond, the gains of the thesis give speeds no unicycle has
MAX_DISTANCE = 1000.0
#: most output samples t_final / dt of one run (memory and time of the sampled trajectory)
MAX_SAMPLES = checks.MAX_SAMPLES


class SimulationError(RuntimeError):
    """The integration could not continue: non-finite value, step-size collapse, work budget spent.

    Parameters
    ----------
    message : str
        What happened, in one line.
    t : float
        Simulated time (s) at which it happened (also the attribute ``t``).
    result : SimulationResult, optional
        The finite trajectory up to ``t`` (also the attribute ``result``).

    Attributes
    ----------
    t : float
        Simulated time at which it happened.
    result : SimulationResult or None
        The finite trajectory up to that time (``status == "failed"``), when there is one.
    """

    def __init__(self, message: str, t: float, result: "SimulationResult | None" = None):
        super().__init__(message)
        self.t = t
        self.result = result


class BoundViolation(SimulationError):
    """A trajectory left a performance bound that the law should guarantee.

    Parameters
    ----------
    message : str
        Which bound, when, and the thesis equation.
    t : float
        Time (s) of the crossing.
    coordinate : str
        The coordinate that crossed (``"r"``, ``"gamma"``, ``"e3"`` ...; also the attribute).
    result : SimulationResult, optional
        The trajectory up to the crossing (also the attribute ``result``).

    Attributes
    ----------
    t : float
        Time of the crossing.
    coordinate : str
        The coordinate that crossed (``"gamma"``, ``"r"``, ``"e3"`` ...).
    result : SimulationResult or None
        The finite trajectory sampled up to the crossing, ``status == "violated"``
        (what ``simulate(..., on_violation="return")`` returns).
    """

    def __init__(self, message: str, t: float, coordinate: str, result: "SimulationResult | None" = None):
        super().__init__(message, t, result)
        self.coordinate = coordinate


# ----------------------------------------------------------------------------- set-up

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


def _floats(name: str, value, n: int) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {n} numbers, got {value!r}") from None
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{name} must be {n} finite numbers, got {value!r}")
    return out


def _context(q0, goal) -> dict:
    """Initial coordinates that parameter defaults may depend on."""
    xg, yg, thg = to_goal_frame(q0[0], q0[1], q0[2], goal)
    r, g, d = polar(xg, yg, thg)
    return {"xg": float(xg), "yg": float(yg), "thg": float(thg), "r": float(r), "gamma": float(g), "delta": float(d),
            "dfl_rho0": 2.0 * max(abs(xg), abs(yg)) or 1.0,
            # xi(0): how far the goal lies ahead along the initial heading
            "xi0": float(-math.cos(thg) * xg - math.sin(thg) * yg)}


def prepare(law: "str | Law", q0, goal=(0.0, 0.0, 0.0), reference: str | None = None,
            t_final: float | None = None, **params) -> Setup:
    """Validate the input and resolve the parameters; raises ``ValueError`` naming the violated condition.

    Parameters
    ----------
    law : str or Law
        A key of :data:`pputils.LAWS` or a :class:`~pputils.laws.Law`.
    q0, goal : tuple of 3 float
        Initial and goal pose in the world frame (m, m, rad).
    reference : str, optional
        Generator of a chapter-4 law (default heating).
    t_final : float, optional
        Horizon (s); default the law's.
    **params
        Law parameters by name; missing ones take the law's defaults.

    Returns
    -------
    Setup
        The law, resolved parameters ``p`` and the initial state in the goal frame.
    """
    law, reference, defaults = _resolve_arguments(law, reference, params)
    q0 = _floats("q0", q0, 3)
    goal = _floats("goal", goal, 3)
    c0 = _context(q0, goal)
    if c0["r"] == 0 and (law.family == "polar" or (law.family == "dfl" and "xi0" not in params)):
        why = ("the polar coordinates (3.1) are undefined there" if law.family == "polar"
               else "the DFL map divides by xi(0) = 0 there (section 2.3)")
        raise ValueError(f"q0 = {q0} starts at the goal position ({goal[0]:g}, {goal[1]:g}) (r(0) = 0): {why}; "
                         "start from another pose")
    p = Params(law=law.key)
    for name, default in defaults.items():
        value = params.get(name, default)
        if callable(value):
            value = value(c0)
        try:
            p[name] = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"parameter {name} must be a number, got {value!r}") from None
        if not math.isfinite(p[name]):
            raise ValueError(f"parameter {name} = {p[name]!r} must be finite")
    fam = family(law)
    fam.before_checks(p, c0, params)
    try:
        if law.checks:
            law.checks(p)
        if reference:
            refs.check(reference, p)
    except ValueError as exc:
        # from exc.__cause__: keeps the chain to a bug in a custom law's function
        raise ValueError(str(exc) + _from_start_note(defaults, params, p, q0, str(exc))) from exc.__cause__
    fam.after_checks(p, c0)
    if t_final is None:
        t_final = law.t_final[reference or "none"]
    t_final = float(t_final)
    if not (math.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final = {t_final!r} must be a positive finite number")
    if t_final > MAX_T_FINAL:
        raise ValueError(f"t_final = {t_final:g} s is over the limit MAX_T_FINAL = {MAX_T_FINAL:g} s: the work of a "
                         "run grows with its horizon (the thesis' longest run is 60 s)")
    if c0["r"] > MAX_DISTANCE:
        raise ValueError(f"q0 is {c0['r']:.3g} m from the goal, over the limit MAX_DISTANCE = {MAX_DISTANCE:g} m: "
                         "the thesis' gains are tuned for starts within a few metres, and from far away the "
                         "inputs and the work of a run grow without bound")
    aux0 = fam.aux0(p, reference)
    y0 = np.array([c0["xg"], c0["yg"], c0["thg"], *aux0], dtype=float)  # pose in the goal frame
    setup = Setup(law, reference, p, goal, q0, y0, t_final)
    try:
        _check_feasible(setup)
    except ValueError as exc:
        # from exc.__cause__: keeps the chain to a bug in a custom law's function
        raise ValueError(str(exc) + _from_start_note(defaults, params, p, q0, str(exc), bounds=True)) from exc.__cause__
    return setup


def _resolve_arguments(law: "str | Law", reference: str | None, params) -> tuple:
    """The checks of :func:`prepare` that do not depend on the pose: (law, reference, defaults).

    Parameters
    ----------
    law : str or Law
        A key of :data:`pputils.LAWS` or a :class:`~pputils.laws.Law`.
    reference : str or None
        Generator of a chapter-4 law (None: the law's first; refused for the other laws).
    params : mapping
        Law parameters by name (only their names are checked here).

    Returns
    -------
    tuple
        The :class:`~pputils.laws.Law`, the reference (None for a law without one) and the
        law's defaults for that reference.

    Raises
    ------
    ValueError
        For an unknown law key, a reference the law does not take, or an unknown parameter name.
    """
    law = get_law(law)
    if law.references != ("none",):  # a law with a reference generator (chapter 4)
        reference = law.references[0] if reference is None else reference
        if not isinstance(reference, str) or reference not in refs.REFERENCES:
            raise ValueError(f"reference must be 'heating' (4.4) or 'oscillator' (4.8)-(4.9), got {reference!r}")
    elif reference is not None and not (isinstance(reference, str) and reference == "none"):
        raise ValueError(f"law {law.key} takes no reference generator (only the chapter-4 laws do), got {reference!r}")
    else:
        reference = None
    defaults = law.defaults[reference or "none"]
    unknown = sorted(set(params) - set(defaults), key=str)
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(map(str, unknown))} for law {law.key}"
                         f"{' with ' + reference if reference else ''}; known: {', '.join(defaults)}")
    return law, reference, defaults


def _from_start_note(defaults: dict, given: dict, p: dict, q0, message: str, bounds: bool = False) -> str:
    """For ``message``: the defaults it involves that the student did not set and that were
    computed from the start q0 (e.g. rho0_r = 2 r(0)); ``bounds``: the message is about the
    bounds at t = 0, which the rho0 parameters set."""
    names = [name for name, defn in defaults.items() if isinstance(defn, FromStart) and name not in given
             and (re.search(rf"\b{re.escape(name)}\b", message) or (bounds and name.startswith("rho0")))]
    if not names:
        return ""
    derived = "; ".join(f"{name} = {defaults[name]!r} = {p[name]:.6g}" for name in names)
    return (f". You did not set {', '.join(names)}: its default depends on the start q0 = {q0} "
            f"({derived}); set it explicitly, or start from another pose")


def _check_feasible(s: Setup) -> None:
    if s.law.bounds is None:
        return
    with np.errstate(invalid="ignore", divide="ignore"):  # the law itself may be undefined there
        coords = closed_loop(s, 0.0, s.y0)[3]
    for name, (lo, hi) in s.law.bounds(0.0, s.p).items():
        value = float(coords[name])
        if not (float(lo) < value < float(hi)):
            eq = s.law.equations.get("bound", "")
            raise ValueError(f"infeasible initial pose for law {s.law.key}: {name}(0) = {value:.6g} must lie "
                             f"strictly inside ({float(lo):.6g}, {float(hi):.6g}) {eq}")


# ----------------------------------------------------------------------------- closed loop

def closed_loop(s: Setup, t, y) -> tuple[Any, Any, list, dict]:
    """Evaluate the law from the state: returns (v, omega, aux_rates, coordinates).

    ``y`` holds the pose in the goal frame and the law's own states. Elementwise in
    numpy, so ``y`` may be one state (shape (n,)) or a batch (shape (n, N)). One state
    is converted to Python floats first, so that the coordinates and the law run on the
    scalar fast paths of :mod:`pputils.kinematics`, :mod:`pputils.limits` and
    :mod:`pputils.performance` (the result is the same). What is computed is the law's
    family's ``evaluate`` (:data:`~pputils.simulation.FAMILIES`).

    Parameters
    ----------
    s : Setup
        From :func:`prepare`.
    t : float or ndarray
        Time (s).
    y : ndarray
        State, shape (n,) or (n, N).

    Returns
    -------
    tuple
        (v, omega, aux_rates, coordinates).
    """
    if np.ndim(y) == 1:
        return FAMILIES[s.law.family].evaluate(s, float(t), y.tolist(), True)
    return FAMILIES[s.law.family].evaluate(s, t, y, False)


# ----------------------------------------------------------------------------- law families

def _polar_loop(s: Setup, t, y, scalar: bool):
    """Polar laws (chapter 3): the coordinates (3.1) from the pose, (v, omega) from the law."""
    r, g, d = polar(y[0], y[1], y[2])
    v, w = s.law.control(t, r, g, d, s.p)
    return v, w, [], {"r": r, "gamma": g, "delta": d}


def _tv_loop(s: Setup, t, y, scalar: bool):
    """Time-varying laws (chapter 4): the error e from the pose and the reference x_d, inputs by (4.1)."""
    p = s.p
    aux = [y[3 + i] for i in range(refs.n_states(s.reference))]
    e1, e2, e3 = tracking_error(y[0], y[1], y[2], aux[0])
    vd = refs.velocity(s.reference, t, aux, e2, p)
    u1, u2 = s.law.control(t, e1, e2, e3, vd, p)
    v = vd * (math.cos(e3) if scalar else np.cos(e3)) - u1
    w = -u2  # omega_d = 0
    return v, w, refs.state_rates(s.reference, aux, vd, p), {"e1": e1, "e2": e2, "e3": e3, "xd": aux[0], "vd": vd}


def _dfl_loop(s: Setup, t, y, scalar: bool):
    """DFL laws (section 2.3): e = position in the goal frame, e' = xi (cos, sin) of the heading."""
    xg, yg, thg, xi = y[0], y[1], y[2], y[3]
    c, sn = (math.cos(thg), math.sin(thg)) if scalar else (np.cos(thg), np.sin(thg))
    dex, dey = xi * c, xi * sn
    u1, u2 = s.law.control(t, xg, yg, dex, dey, s.p)
    a = u1 * c + u2 * sn
    w = (u2 * c - u1 * sn) / xi
    return xi, w, [a], {"ex": xg, "ey": yg, "dex": dex, "dey": dey, "xi": xi}


def _no_hook(*args) -> None:
    return None


def _dfl_before_checks(p: dict, c0: dict, given: dict) -> None:
    if "xi0" not in given and abs(p["xi0"]) < 1e-12:
        raise ValueError("the goal is abeam of the initial heading, so the default xi(0) (distance to the goal "
                         "along the heading) is 0, where the DFL map is singular: set xi0")


def _dfl_after_checks(p: dict, c0: dict) -> None:
    # the sign of each e_i(0) picks the branch of T_b (2.6)
    p["sx"] = 1.0 if c0["xg"] >= 0 else -1.0
    p["sy"] = 1.0 if c0["yg"] >= 0 else -1.0


def _polar_after_checks(p: dict, c0: dict) -> None:
    if c0["r"] == 0:
        raise ValueError("q0 is at the goal position (r = 0), where the polar coordinates (3.1) are undefined")


@dataclass(frozen=True)
class Family:
    """How the simulator, the batch simulator and the turtlesim replica run a family of laws.

    Attributes
    ----------
    name : str
        ``"polar"``, ``"tv"`` or ``"dfl"`` (:attr:`pputils.laws.Law.family`).
    coordinates : tuple of str
        The law's coordinates, computed from the state (``SimulationResult.coords``).
    lyapunov_args, claim_args : tuple of str
        The coordinates V and the claimed V' take, after t (and before p).
    inputs : str
        What ``Law.control`` returns.
    aux_states : callable
        ``aux_states(reference)``: names of the law's own integrated states, after the pose.
    aux0 : callable
        ``aux0(p, reference)``: their initial values.
    events : tuple of str
        Named stop events of the family besides "goal" and the bound crossings
        (:data:`EVENTS`: "singular" stops the polar laws at r = R_MIN).
    branch_params : tuple of str
        Parameters fixed per pose that pick a Python branch of the law (the batch groups poses by them).
    evaluate : callable
        ``evaluate(setup, t, y, scalar) -> (v, omega, aux_rates, coordinates)`` (:func:`closed_loop`).
    before_checks, after_checks : callable
        Family-specific checks of the resolved parameters, before and after the law's own.
    """

    name: str
    coordinates: tuple[str, ...]
    lyapunov_args: tuple[str, ...]
    claim_args: tuple[str, ...]
    inputs: str
    aux_states: Callable[[str | None], tuple[str, ...]]
    aux0: Callable[[dict, str | None], list]
    events: tuple[str, ...]
    evaluate: Callable
    branch_params: tuple[str, ...] = ()
    before_checks: Callable = _no_hook
    after_checks: Callable = _no_hook


#: every law family, keyed by ``Law.family``
FAMILIES: Mapping[str, Family] = MappingProxyType({
    "polar": Family(name="polar", coordinates=("r", "gamma", "delta"), lyapunov_args=("r", "gamma", "delta"),
                    claim_args=("r", "gamma", "delta"), inputs="(v, omega)", aux_states=lambda ref: (),
                    aux0=lambda p, ref: [], events=("singular",), evaluate=_polar_loop,
                    after_checks=_polar_after_checks),
    "tv": Family(name="tv", coordinates=("e1", "e2", "e3", "xd", "vd"), lyapunov_args=("e1", "e2", "e3"),
                 claim_args=("e1", "e2", "e3", "vd"), inputs="(u1, u2) of (4.1)",
                 aux_states=lambda ref: ("xd",) if ref == "heating" else ("xd", "vdx"),
                 aux0=lambda p, ref: refs.initial_state(ref, p), events=(), evaluate=_tv_loop),
    "dfl": Family(name="dfl", coordinates=("ex", "ey", "dex", "dey", "xi"), lyapunov_args=("ex", "ey", "dex", "dey"),
                  claim_args=("ex", "ey", "dex", "dey"), inputs="(u1, u2) = (x'', y'')",
                  aux_states=lambda ref: ("xi",), aux0=lambda p, ref: [p["xi0"]], events=(), evaluate=_dfl_loop,
                  branch_params=("sx", "sy"), before_checks=_dfl_before_checks, after_checks=_dfl_after_checks),
})

#: named stop events a family may list: event(t, y) crosses zero downwards when it happens
EVENTS: Mapping[str, Callable] = MappingProxyType({
    "singular": lambda t, y: math.hypot(y[0], y[1]) - R_MIN,
})


def family(law: "str | Law") -> Family:
    """The :class:`Family` of a law; ``ValueError`` for an unknown family name.

    Parameters
    ----------
    law : str or Law
        A key of :data:`pputils.LAWS` (``"3.16"``) or a :class:`~pputils.laws.Law`; an unknown
        key raises ``ValueError`` listing the known ones.

    Returns
    -------
    Family
        The entry of :data:`~pputils.simulation.FAMILIES` for :attr:`pputils.laws.Law.family`.
    """
    law = get_law(law)
    try:
        return FAMILIES[law.family]
    except KeyError:
        raise ValueError(f"law {law.key}: unknown family {law.family!r}; known: {', '.join(FAMILIES)}") from None


def _rhs(s: Setup) -> Callable:
    def f(t, y):
        if y.ndim == 1:  # what solve_ivp passes: one state
            try:
                v, w, aux_rates, _ = closed_loop(s, t, y)
                th = float(y[2])
                out = np.array([v * math.cos(th), v * math.sin(th), w, *aux_rates], dtype=float)
            except (ValueError, ArithmeticError) as exc:  # math.sin(inf) and the like: not finite
                if not _math_error(exc):
                    raise
                return np.full(y.shape, np.nan)
            if not all(map(math.isfinite, out.tolist())):
                out[:] = np.nan  # makes the integrator reject the step
            return out
        v, w, aux_rates, _ = closed_loop(s, t, y)
        out = np.empty_like(y)
        out[0] = v * np.cos(y[2])
        out[1] = v * np.sin(y[2])
        out[2] = w
        out[3:] = aux_rates
        if not np.all(np.isfinite(out)):
            out[:] = np.nan  # makes the integrator reject the step
        return out
    return f


def _settled(s: Setup, y, v, w, tol: float) -> float:
    """Negative when the robot is at the goal within ``tol`` and at rest (``|v| + |omega| < tol``).

    Only the speed counts for the DFL laws, which do not regulate the heading.
    """
    err = goal_error(float(y[0]), float(y[1]), float(y[2]), s.law.regulates_heading)
    if s.law.regulates_heading:
        return max(err, abs(v) + abs(w)) - tol
    return max(err, abs(v)) - tol


def settling_time(t: np.ndarray, err: np.ndarray, tol: float, interpolate: bool = True) -> float | None:
    """The time after which ``err`` stays below ``tol`` to the end of the samples (one definition).

    None if the last sample is not below ``tol``. A transient pass below ``tol`` does not
    count. With ``interpolate`` the crossing is placed by linear interpolation between the
    two samples around it; without, it is the first sample of the final stretch below ``tol``
    (the turtlesim log, sampled at turtlesim's own steps).

    Parameters
    ----------
    t : ndarray
        Sample times (s), increasing.
    err : ndarray
        The error at those times, same length as ``t``: the goal error of
        :func:`pputils.kinematics.goal_error` (m + rad), as the results and the turtlesim log use it.
    tol : float
        The threshold, in the units of ``err``; a sample counts as settled when ``err < tol``.
    interpolate : bool, optional
        True (the default): interpolate linearly between the last sample at or above ``tol``
        and the next one; False: return the time of that next sample.

    Returns
    -------
    float or None
        The settling time (s): 0.0 if every sample is below ``tol``; None if the last one is not.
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
    """First time at which ``err`` drops below ``tol`` (None if never); it may leave again after.

    Not the time to goal (:func:`~pputils.simulation.settling_time`): a swing through the goal counts here. Linear
    interpolation between samples, as :func:`~pputils.simulation.settling_time`, so that the settling time is never
    earlier than the first arrival at the same tolerance.

    Parameters
    ----------
    t, err : ndarray
        Sample times (s) and the error at them (m + rad for the pose error).
    tol : float
        Threshold.

    Returns
    -------
    float or None
        The time (s).
    """
    idx = np.flatnonzero(err < tol)
    if not idx.size:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    e0, e1 = err[i - 1], err[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (e0 - tol) / (e0 - e1))


# ----------------------------------------------------------------------------- result

@dataclass
class SimulationResult:
    """Trajectory and diagnostics of one simulation (arrays sampled on a uniform grid).

    Attributes
    ----------
    t, x, y, theta, v, omega : ndarray
        Time, world-frame pose and inputs.
    coords : dict of ndarray
        The law's own coordinates: ``r, gamma, delta`` (polar), ``e1, e2, e3, xd, vd``
        (time-varying) or ``ex, ey, dex, dey, xi`` (DFL). Also readable as attributes
        (``res.gamma``).
    perf : dict of ndarray
        Each performance function in use (``rho``, ``rho_r``, ``rho_g`` ...).
    bounds : dict of (ndarray, ndarray)
        Lower and upper bound of each bounded coordinate.
    V, Vdot_claim : ndarray
        The law's Lyapunov function, and the derivative the thesis claims, along the trajectory.
    status : {"goal", "t_final", "singular", "violated", "failed"}
        Why the integration stopped: at rest at the goal, end of the horizon, r = R_MIN (polar
        laws), a bound crossed (``on_violation="return"``, or ``BoundViolation.result``), or
        the run could not continue (``SimulationError.result``).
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

    def freeze(self) -> "SimulationResult":
        """Make the result read-only (arrays ``writeable=False``, tables read-only views) and return it.

        The figure modules cache their results; a frozen result cannot be altered by an
        exercise (``res.x[0] = 5`` raises ``ValueError``), so later figures stay right.
        """
        for name in ("t", "x", "y", "theta", "v", "omega", "V", "Vdot_claim"):
            _read_only(getattr(self, name))
        for table in (self.coords, self.perf):
            for a in table.values():
                _read_only(a)
        for lo, hi in self.bounds.values():
            _read_only(lo)
            _read_only(hi)
        for name in ("params", "coords", "perf", "bounds", "extra"):
            table = self.__dict__[name]
            if not isinstance(table, MappingProxyType):
                object.__setattr__(self, name, MappingProxyType(table))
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
        xg, yg, thg = to_goal_frame(self.x, self.y, self.theta, self.goal)
        return goal_error(xg, yg, thg, self.regulates_heading)

    def time_to_goal(self, tol: float = 0.01) -> float | None:
        """Settling time: the time after which the goal error stays below ``tol`` to the end of the run.

        None if the error is not below ``tol`` at the end. A transient pass through the
        tolerance (the heading swinging through theta_d while the robot still turns) does
        not count. Linear interpolation between samples (:func:`~pputils.simulation.settling_time`).

        Parameters
        ----------
        tol : float
            Goal-error threshold (m + rad).

        Returns
        -------
        float or None
            The settling time (s).
        """
        return settling_time(self.t, self.goal_error, tol)

    def margins(self) -> dict:
        """Smallest distance of each bounded coordinate to its bounds, and when it happened."""
        out = {}
        for name, (lo, hi) in self.bounds.items():
            c = self.coords[name]
            m = np.minimum(c - lo, hi - c)
            i = int(np.argmin(m))
            out[name] = {"margin": float(m[i]), "t": float(self.t[i]), "respected": bool(np.all(m > 0))}
        return out

    def summary(self, tol: float = 0.01) -> dict:
        """The JSON summary printed by the command line.

        Parameters
        ----------
        tol : float
            Goal-error threshold of :meth:`time_to_goal`.

        Returns
        -------
        dict
            Law, pose, parameters, status, end time, final error, time to goal, peak
            inputs and bound margins (plain Python values).
        """
        ttg = self.time_to_goal(tol)
        return {
            "law": self.law,
            "reference": self.reference,
            "q0": list(self.q0),
            "goal": list(self.goal),
            "params": {k: v for k, v in self.params.items() if k not in ("sx", "sy")},
            "status": self.status,
            "message": self.message,
            "t_end": float(self.t[-1]),
            "final_pose": [float(self.x[-1]), float(self.y[-1]), float(self.theta[-1])],
            "final_goal_error": float(self.goal_error[-1]),
            "time_to_goal": ttg,
            "goal_tolerance": tol,
            "peak_abs_v": float(np.max(np.abs(self.v))),
            "peak_abs_omega": float(np.max(np.abs(self.omega))),
            "bounds": self.margins(),
        }


# ----------------------------------------------------------------------------- integration loop

#: ``solve_ivp`` method names and the solver classes they stand for
METHODS = {"RK23": RK23, "RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF, "LSODA": LSODA}
#: machine epsilon; event times are located to 4 EPS, as ``solve_ivp`` does
_EPS = np.finfo(float).eps


@dataclass
class _Run:
    """What :func:`_integrate` did: the accepted steps, why it stopped, and the work it took."""

    ts: list
    interpolants: list
    alt_segment: bool
    y_end: np.ndarray
    event: int | None = None          # index of the terminal event that stopped the run
    failure: str | None = None        # why the run could not continue (non-finite, collapse, budget)
    t_fail: float = math.nan          # time of the failure
    n_eval: int = 0                   # right-hand-side evaluations (all of them, Jacobians included)
    n_steps: int = 0                  # accepted steps
    nfev: int = 0                     # the solver's own count (what solve_ivp reports)
    switched: str = ""                # set when an implicit solver accepted a non-finite step

    @property
    def t_end(self) -> float:
        return float(self.ts[-1])

    def solution(self) -> OdeSolution:
        try:
            return OdeSolution(self.ts, self.interpolants, alt_segment=self.alt_segment)
        except TypeError:  # scipy < 1.14 has no alt_segment
            return OdeSolution(self.ts, self.interpolants)


def _read_only(a) -> None:
    if isinstance(a, np.ndarray):
        a.flags.writeable = False


def _finite(values) -> bool:
    return all(map(math.isfinite, values))


def _integrate(s: Setup, f: Callable, method, rtol: float, atol, events: list, at: Callable,
               max_evals: int) -> _Run:
    """Step the solver the way ``solve_ivp(dense_output=True, events=...)`` does, checking every step.

    The stepping, the dense output and the location of the (terminal, direction -1) events
    are those of :func:`scipy.integrate.solve_ivp` (same calls in the same order, so the same
    numbers). Added after every accepted step:

    * the new state and the law's inputs there must be finite. The explicit Runge-Kutta
      methods reject a step with a non-finite stage by themselves; LSODA, BDF and Radau may
      accept one. Then the step is dropped and the run goes on from the last finite state
      with DOP853 at the same tolerances, which rejects such steps (so a bound crossing is
      found by its event, with its time). A second non-finite step ends the run.
    * the work budget: more than ``max_evals`` right-hand-side evaluations end the run, and
      so does, once a twentieth of it is spent, a pace that would need more than 100
      budgets to reach t_final (the step size has collapsed without the solver giving up).
    """
    count = [0]

    def fun(t, y):
        count[0] += 1
        return f(t, y)

    cls = METHODS.get(method, method) if isinstance(method, str) else method
    if isinstance(cls, str) or not (isinstance(cls, type) and issubclass(cls, OdeSolver)):
        raise ValueError(f"method must be one of {', '.join(METHODS)} (or an OdeSolver class), got {method!r}")
    solver = cls(fun, 0.0, s.y0, s.t_final, rtol=rtol, atol=atol)
    run = _Run(ts=[0.0], interpolants=[], alt_segment=cls in (BDF, LSODA), y_end=s.y0)
    g = np.asarray([ev(0.0, s.y0) for ev in events])
    y_prev = s.y0
    while True:
        try:
            solver.step()
            stepped = True
        except (ValueError, ArithmeticError) as exc:  # an implicit solver factorising a non-finite Jacobian
            if not (isinstance(exc, np.linalg.LinAlgError) or "infs or NaNs" in str(exc) or _math_error(exc)):
                raise
            stepped = False
        run.n_eval, run.nfev = count[0], int(solver.nfev)
        if stepped and solver.status == "failed":
            run.failure, run.t_fail = "collapse", float(solver.t)
            return run
        if stepped:
            t_old, t, y = solver.t_old, solver.t, solver.y
        else:
            t_old, t, y = run.ts[-1], float(solver.t), np.full(s.y0.shape, np.nan)
        finite = _finite(y.tolist())
        if finite:
            try:
                v, w, _ = at(t, y)
                finite = _finite((float(v), float(w)))
            except (ValueError, ArithmeticError) as exc:
                if not _math_error(exc):
                    raise
                finite = False
        if not finite:
            if cls in (RK23, RK45, DOP853) or run.switched:
                run.failure, run.t_fail = "nonfinite", float(t)
                return run
            run.switched = (f"{cls.__name__} accepted a non-finite step at t = {t:.6g} s; "
                            f"continued with DOP853 from t = {t_old:.6g} s")
            cls = DOP853
            solver = DOP853(fun, t_old, y_prev, s.t_final, rtol=rtol, atol=atol)
            continue
        run.n_steps += 1
        sol = solver.dense_output()
        run.interpolants.append(sol)
        g_new = np.asarray([ev(t, y) for ev in events])
        active = np.nonzero((g >= 0) & (g_new <= 0))[0]  # direction -1 crossings (find_active_events)
        if active.size:
            roots = np.asarray([brentq(lambda tt, ev=events[i]: ev(tt, sol(tt)), t_old, t,
                                       xtol=4 * _EPS, rtol=4 * _EPS) for i in active])
            first = int(np.argsort(roots)[0])  # every event is terminal: the earliest stops the run
            run.event, t = int(active[first]), float(roots[first])
            y = sol(t)
        g = g_new
        if len(run.ts) > 1 and run.ts[-1] == t:
            run.interpolants.pop()
        else:
            run.ts.append(t)
        run.y_end = y
        y_prev = solver.y
        run.n_eval, run.nfev = count[0], int(solver.nfev)  # dense output may evaluate f too (DOP853)
        if run.event is not None or solver.status == "finished":
            return run
        if count[0] > max_evals:
            run.failure, run.t_fail = "budget", float(t)
            return run
        # the pace check: once a twentieth of the budget is spent, a run whose pace would need
        # more than 100 budgets to reach t_final is given up now (a stalled, stiff run)
        if count[0] > max_evals // 20 and count[0] * s.t_final > 100.0 * max_evals * t:
            run.failure, run.t_fail = "pace", float(t)
            return run


def _pressed_bound(s: Setup, run: _Run, at: Callable) -> tuple[str, float, float] | None:
    """The bound the last finite state of a failed run is pressed against (margin < 1e-6 of its width), if any."""
    if s.law.bounds is None:
        return None
    t = run.t_end
    try:
        margins = at(t, np.asarray(run.y_end, dtype=float))[2]
    except (ValueError, ArithmeticError):
        return None
    for name, (lo, hi) in s.law.bounds(t, s.p).items():
        lo, hi = float(lo), float(hi)
        if margins.get(name, math.inf) < 1e-6 * (hi - lo):
            return name, lo, hi
    return None


def _largest(s: Setup) -> str:
    """`` (largest parameter: k2 = 1e+200)``, for the messages of a stiff run ('' without parameters)."""
    big = max(((k, v) for k, v in s.p.items() if k not in ("sx", "sy")), key=lambda kv: abs(kv[1]), default=None)
    return f" (largest parameter: {big[0]} = {big[1]:.3g})" if big is not None else ""


def _likely_cause(s: Setup, run: _Run) -> str:
    """A sentence on why a run spent its work budget."""
    h = float(run.ts[-1] - run.ts[-2]) if len(run.ts) > 1 else 0.0
    largest = _largest(s)
    if run.t_end < 0.5 * s.t_final and h < 1e-4 * s.t_final:
        return (f"the step size fell to {h:.3g} s: the closed loop is stiff, most likely a gain is too large"
                f"{largest}, or the pose is pressed against a barrier")
    return (f"the horizon t_final = {s.t_final:g} s is long for this law at these settings{largest}; "
            "shorten it or raise max_evals")


# ----------------------------------------------------------------------------- simulate

def simulate(law: "str | Law", q0, t_final: float | None = None, goal=(0.0, 0.0, 0.0),
             reference: str | None = None, *, method: str | None = None, rtol: float | None = None,
             atol: float | None = None, dt: float = 0.01, stop_tol: float = 1e-3,
             on_violation: str = "raise", max_evals: int = MAX_EVALS, **params) -> SimulationResult:
    """Simulate the unicycle (2.1) under ``law`` from the pose ``q0``.

    Parameters
    ----------
    law : str or Law
        A key of :data:`pputils.LAWS` (``"3.16"``) or a :class:`~pputils.laws.Law`.
    q0 : (x, y, theta)
        Initial pose in the world frame (m, m, rad), at most :data:`~pputils.simulation.MAX_DISTANCE` from the goal.
    t_final : float, optional
        Simulated time, at most :data:`~pputils.simulation.MAX_T_FINAL`; default: the law's value for its main
        thesis figure.
    goal : (x_d, y_d, theta_d)
        Goal pose; the laws are applied in the goal frame.
    reference : {"heating", "oscillator"}, optional
        Desired-velocity generator of the chapter-4 laws ((4.4) or (4.8)-(4.9)); default heating.
    method, rtol, atol : optional
        Integrator (a ``solve_ivp`` method name) and tolerances; each one left out takes the
        law's measured choice (:func:`~pputils.simulation.integrator`, :data:`~pputils.simulation.INTEGRATOR`).
    dt : float
        Output sampling step (the integrator chooses its own steps); t_final / dt is at most
        :data:`~pputils.simulation.MAX_SAMPLES`.
    stop_tol : float
        The run stops when ``|position error| + |heading error| < stop_tol`` and the robot is
        at rest, ``|v| + |omega| < stop_tol`` (DFL: position and ``|v|`` only).
    on_violation : {"raise", "return"}
        What a bound crossing does: raise :class:`BoundViolation` (default), or return the
        trajectory up to the crossing with ``status == "violated"``.
    max_evals : int
        Work budget: right-hand-side evaluations before the run is given up with a
        :class:`SimulationError` (default :data:`~pputils.simulation.MAX_EVALS`).
    **params
        Law parameters by their public names (``k1``, ``rho0_r`` ...); missing ones take
        the thesis' values for the law's main figure.

    Returns
    -------
    SimulationResult
        Finite arrays only: a run never returns NaN or inf.

    Raises
    ------
    ValueError
        Infeasible initial pose, parameter out of range, unknown parameter or law, or a
        horizon, distance or number of samples over its limit.
    BoundViolation
        A bound the law guarantees was crossed (with the time it happened, and in
        ``.result`` the trajectory up to it).
    SimulationError
        Non-finite state, input or Lyapunov function, step-size collapse, or the work budget
        spent (with the time it happened, and in ``.result`` the trajectory up to it).
    """
    law = get_law(law)
    q0, goal = checks.pose(q0, "q0"), checks.pose(goal, "goal")
    t_final, rtol, atol = (checks.optional_positive(v, n) for v, n in ((t_final, "t_final"), (rtol, "rtol"),
                                                                        (atol, "atol")))
    dt, stop_tol = checks.positive(dt, "dt"), checks.positive(stop_tol, "stop_tol")
    params = checks.params(params, f"(law {law.key})")
    if on_violation not in ("raise", "return"):
        raise ValueError(f"on_violation must be 'raise' or 'return', got {on_violation!r}")
    s = prepare(law, q0, goal, reference, t_final, **params)
    checks.sample_count(s.t_final, dt)
    chosen = integrator(s.law, s.reference)
    method = chosen[0] if method is None else method
    rtol = chosen[1] if rtol is None else rtol
    atol = chosen[2] if atol is None else atol
    max_evals = checks.count(max_evals, "max_evals", "right-hand-side evaluations")
    f = _rhs(s)
    if not np.all(np.isfinite(f(0.0, s.y0.copy()))):
        raise SimulationError(f"law {s.law.key} gives a non-finite input at t = 0 from q0 = {s.q0}", 0.0)

    cache: dict = {}

    def at(t, y) -> tuple:
        """(v, omega, margins) at (t, y), computed once for all the event functions of a step."""
        key = (t, y.tobytes())
        if cache.get("key") != key:
            v, w, _, coords = closed_loop(s, t, y)
            margins = {}
            if s.law.bounds is not None:
                for name, (lo, hi) in s.law.bounds(t, s.p).items():
                    c = float(coords[name])
                    margins[name] = min(c - float(lo), float(hi) - c)
            cache["key"], cache["val"] = key, (v, w, margins)
        return cache["val"]

    # terminal events, all crossing zero downwards; their names say what each one means
    names: list[str] = ["goal"]

    def goal_event(t, y):
        v, w, _ = at(t, y)
        return _settled(s, y, v, w, stop_tol)

    events: list[Callable] = [goal_event]
    for name in FAMILIES[s.law.family].events:
        names.append(name)
        events.append(EVENTS[name])
    bound_names = list(s.law.bounds(0.0, s.p)) if s.law.bounds is not None else []
    for name in bound_names:
        names.append("bound:" + name)
        events.append(lambda t, y, name=name: at(t, y)[2][name])

    atol_vec = np.full(s.y0.shape, float(atol))
    atol_vec[:2] = min(ATOL_POS, atol)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # non-finite values are checked
        run = _integrate(s, f, method, rtol, atol_vec, events, at, int(max_evals))
    extra = {"method": method if isinstance(method, str) else method.__name__, "rtol": float(rtol),
             "atol": float(atol), "n_eval": run.n_eval, "n_steps": run.n_steps}
    if run.switched:
        extra["switched"] = run.switched

    def partial(status: str, message: str) -> SimulationResult | None:
        if len(run.ts) < 2:
            return None
        res, _ = _sample(s, run, dt, status, message)
        if res is not None:
            res.extra.update(extra)
        return res

    if run.failure is not None:
        t_ok = run.t_end
        if run.failure == "budget":
            msg = (f"law {s.law.key}: work budget of max_evals = {max_evals} right-hand-side evaluations spent at "
                   f"t = {run.t_fail:.6g} s of t_final = {s.t_final:g} s ({run.n_steps} steps): "
                   + _likely_cause(s, run))
        elif run.failure == "pace":
            msg = (f"law {s.law.key}: the run stalled: {run.n_eval} right-hand-side evaluations reached only "
                   f"t = {run.t_fail:.3g} s of t_final = {s.t_final:g} s, a pace that would need over "
                   f"{100 * max_evals:.0e} (the budget max_evals is {max_evals}): " + _likely_cause(s, run))
        else:
            if run.failure == "collapse":
                msg = (f"law {s.law.key}: integration stopped at t = {run.t_fail:.6g} s (the step size collapsed): "
                       "the state is at a singular point or a barrier, or the closed loop is stiff there, most likely "
                       f"a gain is too large{_largest(s)}")
            else:
                msg = (f"law {s.law.key}: the state or the input became non-finite between t = {t_ok:.6g} s and "
                       f"{run.t_fail:.6g} s; the last finite state is at t = {t_ok:.6g} s")
            pressed = _pressed_bound(s, run, at)
            if pressed is not None:
                name, lo, hi = pressed
                msg = (f"law {s.law.key}: {name} reached its bound ({lo:.6g}, {hi:.6g}) at t = {t_ok:.6g} s "
                       f"{s.law.equations.get('bound', '')}".rstrip()
                       + f"; the law is not defined past it, so the integration stopped there ({msg})")
                res = partial("violated", msg)
                if on_violation == "return" and res is not None:
                    return res
                raise BoundViolation(msg, t_ok, name, res)
        raise SimulationError(msg, run.t_fail, partial("failed", msg))

    status, message = "t_final", f"reached t_final = {s.t_final:g} s"
    event = names[run.event] if run.event is not None else None
    if event == "goal":
        status, message = "goal", f"at rest at the goal within {stop_tol:g} at t = {run.t_end:.6g} s"
    elif event == "singular":
        status, message = "singular", f"stopped at r = {R_MIN:g} (polar coordinates singular) at t = {run.t_end:.6g} s"
    elif event is not None:  # a bound crossed
        name = event.split(":", 1)[1]
        tb = run.t_end
        lo, hi = s.law.bounds(tb, s.p)[name]
        message = (f"law {s.law.key}: {name} reached its bound ({float(lo):.6g}, {float(hi):.6g}) "
                   f"at t = {tb:.6g} s {s.law.equations.get('bound', '')}").rstrip()
        res, t_bad = _sample(s, run, dt, "violated", message, drop_last=True)
        if res is not None:
            res.extra.update(extra)
        if t_bad is None:
            if on_violation == "return" and res is not None:
                return res
            raise BoundViolation(message, tb, name, res)
        raise _non_finite(s, t_bad, res)
    res, t_bad = _sample(s, run, dt, status, message)
    if res is not None:
        res.extra.update(extra)
    if t_bad is None:
        return res
    raise _non_finite(s, t_bad, res)


def _non_finite(s: Setup, t_bad: float, res: SimulationResult | None) -> SimulationError:
    msg = (f"law {s.law.key}: non-finite value (input, coordinate or Lyapunov function V) at t = {t_bad:.6g} s"
           + ("; the result holds the trajectory before it" if res is not None else ""))
    if res is not None:
        res.status, res.message = "failed", msg
    return SimulationError(msg, t_bad, res)


def _sample(s: Setup, run: _Run, dt: float, status: str, message: str,
            drop_last: bool = False) -> tuple[SimulationResult | None, float | None]:
    """The trajectory on the grid t = k dt (plus the end time), and the time of its first non-finite sample.

    The result is cut before a non-finite sample (so it holds finite arrays only; None if the
    first sample is not finite). With
    ``drop_last`` (a bound crossing) a last sample that is not finite (a barrier function
    exactly at its bound) is dropped without being reported.
    """
    t_end = run.t_end
    sol = run.solution()
    n = int(math.floor(t_end / dt + 1e-9))
    t = np.arange(n + 1) * dt
    if t[-1] < t_end - 1e-12:
        t = np.append(t, t_end)
    Y = sol(t)
    Y[:, -1] = run.y_end
    with np.errstate(all="ignore"):
        v, w, _, coords = closed_loop(s, t, Y)
        v = np.broadcast_to(v, t.shape).astype(float)
        w = np.broadcast_to(w, t.shape).astype(float)
        coords = {k: np.broadcast_to(np.asarray(val, dtype=float), t.shape).copy() for k, val in coords.items()}
        law, p = s.law, s.p
        fam = FAMILIES[law.family]
        V = law.lyapunov(t, *(coords[a] for a in fam.lyapunov_args), p)
        Vc = law.vdot_claim(t, *(coords[a] for a in fam.claim_args), p)
        V = np.broadcast_to(np.asarray(V, dtype=float), t.shape)
        Vc = np.broadcast_to(np.asarray(Vc, dtype=float), t.shape)
        perf = {}
        for name, (a, b, c) in {"rho": ("rho0", "rho_inf", "l"), "rho_r": ("rho0_r", "rho_inf_r", "l_r"),
                                "rho_g": ("rho0_g", "rho_inf_g", "l_g")}.items():
            if a in p:
                perf[name] = pf.rho(t, p[a], p[b], p[c])
        if "rho_bar" in p:
            perf["rho_bar"] = np.full_like(t, p["rho_bar"])
        bounds = {}
        if law.bounds is not None:
            for name, (lo, hi) in law.bounds(t, p).items():
                bounds[name] = (np.broadcast_to(lo, t.shape).astype(float), np.broadcast_to(hi, t.shape).astype(float))
        x, y, theta = from_goal_frame(Y[0], Y[1], Y[2], s.goal)
    columns = [Y, v, w, V, Vc, *coords.values()]
    ok = np.logical_and.reduce([np.isfinite(a).all(axis=0) if a.ndim == 2 else np.isfinite(a) for a in columns])
    t_bad = None
    keep = t.size
    if not ok.all():
        first = int(np.argmin(ok))
        if drop_last and first == t.size - 1:
            keep = first
        else:
            keep, t_bad = first, float(t[first])
    if keep == 0:
        return None, t_bad
    if keep < t.size:
        cut = slice(0, keep)
        t, x, y, theta, v, w, V, Vc = (a[cut] for a in (t, x, y, theta, v, w, V, Vc))
        coords = {k: a[cut] for k, a in coords.items()}
        perf = {k: a[cut] for k, a in perf.items()}
        bounds = {k: (lo[cut], hi[cut]) for k, (lo, hi) in bounds.items()}
    res = SimulationResult(
        law=law.key, reference=s.reference, params=dict(p), q0=s.q0, goal=s.goal, t=t,
        x=x, y=y, theta=theta, v=v, omega=w, coords=coords, perf=perf,
        bounds=bounds, V=np.array(V, dtype=float), Vdot_claim=np.array(Vc, dtype=float),
        status=status, message=message, nfev=run.nfev, regulates_heading=law.regulates_heading)
    return res, t_bad
