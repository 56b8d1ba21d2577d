"""The law families: the coordinates a law reads from the pose, its signature, and its own states.

A simulator's state is the goal-frame pose followed by the family's own states (the DFL integrator
xi, or chapter 4's reference generator). At every evaluation :func:`closed_loop` reads the law's
coordinates from the pose, as a robot would, and turns the law's output into (v, omega).

=========  ===================================  ==========================================
family     control function                     applied as
=========  ===================================  ==========================================
polar      ``control(t, r, gamma, delta, p)``   (v, omega) directly (chapter 3)
tv         ``control(t, e1, e2, e3, vd, p)``    v = vd cos e3 - u1, omega = -u2 (4.1)
dfl        ``control(t, ex, ey, dex, dey, p)``  (x'', y''); xi' = a, omega from (u1, u2) (2.3)
=========  ===================================  ==========================================

Parameters
----------
s : Setup
    A run's set-up (:func:`pputils.simulation.prepare`): law, parameters ``p``, reference.
t : float or ndarray
    Time (s).
y : ndarray
    State: pose in the goal frame, then the family's own states; shape (n,) or (n, N).
q0, goal : tuple of 3 float
    Start and goal pose in the world frame (m, m, rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Mapping

import numpy as np

from . import checks
from . import references as refs
from .kinematics import polar, to_goal_frame, tracking_error

__all__ = ["Family", "FAMILIES", "EVENTS", "R_MIN", "closed_loop", "initial_coordinates"]

#: distance below which the polar coordinates (3.1) are singular: a polar run stops there
R_MIN = 1e-12


def initial_coordinates(q0, goal) -> dict:
    """The start's coordinates in the goal frame, which parameter defaults may depend on (``c0``)."""
    xg, yg, thg = to_goal_frame(q0[0], q0[1], q0[2], goal)
    r, g, d = polar(xg, yg, thg)
    return {"xg": float(xg), "yg": float(yg), "thg": float(thg), "r": float(r), "gamma": float(g), "delta": float(d),
            "dfl_rho0": 2.0 * max(abs(xg), abs(yg)) or 1.0, "q0": tuple(q0), "goal": tuple(goal),
            # xi(0): how far the goal lies ahead along the initial heading
            "xi0": float(-math.cos(thg) * xg - math.sin(thg) * yg)}


def _polar_coords(s, t, y, scalar: bool) -> dict:
    return dict(zip(("r", "gamma", "delta"), polar(y[0], y[1], y[2])))


def _polar(s, t, y, scalar: bool):
    c = _polar_coords(s, t, y, scalar)
    v, w = s.law.control(t, c["r"], c["gamma"], c["delta"], s.p)
    return v, w, [], c


def _tv_coords(s, t, y, scalar: bool) -> dict:
    aux = [y[3 + i] for i in range(refs.n_states(s.reference))]
    e1, e2, e3 = tracking_error(y[0], y[1], y[2], aux[0])
    return {"e1": e1, "e2": e2, "e3": e3, "xd": aux[0], "vd": refs.velocity(s.reference, t, aux, e2, s.p)}


def _tv(s, t, y, scalar: bool):
    c = _tv_coords(s, t, y, scalar)
    u1, u2 = s.law.control(t, c["e1"], c["e2"], c["e3"], c["vd"], s.p)
    v = c["vd"] * (math.cos(c["e3"]) if scalar else np.cos(c["e3"])) - u1
    aux = [y[3 + i] for i in range(refs.n_states(s.reference))]
    return v, -u2, refs.state_rates(s.reference, aux, c["vd"], s.p), c


def _dfl_coords(s, t, y, scalar: bool, trig: bool = False):
    c, sn = (math.cos(y[2]), math.sin(y[2])) if scalar else (np.cos(y[2]), np.sin(y[2]))
    k = {"ex": y[0], "ey": y[1], "dex": y[3] * c, "dey": y[3] * sn, "xi": y[3]}
    return (k, c, sn) if trig else k


def _dfl(s, t, y, scalar: bool):
    (k, c, sn), xi = _dfl_coords(s, t, y, scalar, trig=True), y[3]
    u1, u2 = s.law.control(t, k["ex"], k["ey"], k["dex"], k["dey"], s.p)
    return xi, (u2 * c - u1 * sn) / xi, [u1 * c + u2 * sn], k


def _polar_start(p: dict, c0: dict, given: Mapping) -> None:
    if c0["r"] == 0:
        raise ValueError(f"q0 = {c0['q0']} starts at the goal position ({c0['goal'][0]:g}, {c0['goal'][1]:g}) "
                         "(r(0) = 0): the polar coordinates (3.1) are undefined there; start from another pose")


def _dfl_start(p: dict, c0: dict, given: Mapping) -> None:
    if "xi0" not in given and abs(p["xi0"]) < 1e-12:
        if c0["r"] == 0:
            raise ValueError(f"q0 = {c0['q0']} starts at the goal position (r(0) = 0): the DFL map divides by "
                             "xi(0) = 0 there (section 2.3); start from another pose, or set xi0")
        raise ValueError("the goal is abeam of the initial heading, so the default xi(0) (distance to the goal "
                         "along the heading) is 0, where the DFL map is singular: set xi0")
    checks.xi0(p)
    p["sx"] = 1.0 if c0["xg"] >= 0 else -1.0  # the sign of each e_i(0) picks the branch of T_b (2.6)
    p["sy"] = 1.0 if c0["yg"] >= 0 else -1.0


@dataclass(frozen=True)
class Family:
    """How every simulator runs a family of laws.

    ``args``/``returns`` are the control function's signature; ``lyapunov_args``/``claim_args`` the
    coordinates V and the claimed V' take after t; ``aux_states(reference)``/``aux0(p, reference)``
    the family's own integrated states; ``events`` its named stop events (:data:`EVENTS`);
    ``branch_params`` per-pose parameters that pick a Python branch (a batch groups poses by them);
    ``evaluate(s, t, y, scalar) -> (v, omega, aux_rates, coordinates)`` and ``coords(s, t, y, scalar)``
    the coordinates alone (no law evaluated: the bound events); ``start(p, c0, given)``
    checks the start and completes ``p`` (one home for r(0) != 0 and xi(0) != 0).
    """

    name: str
    coordinates: tuple[str, ...]
    args: tuple[str, ...]
    returns: str
    lyapunov_args: tuple[str, ...]
    claim_args: tuple[str, ...]
    aux_states: Callable[[str | None], tuple[str, ...]]
    aux0: Callable[[dict, str | None], list]
    evaluate: Callable
    coords: Callable
    events: tuple[str, ...] = ()
    branch_params: tuple[str, ...] = ()
    start: Callable = lambda p, c0, given: None


_POLAR = ("r", "gamma", "delta")
_DFL = ("ex", "ey", "dex", "dey")
#: every law family, keyed by ``Law.family``
FAMILIES: Mapping[str, Family] = MappingProxyType({
    "polar": Family("polar", _POLAR, ("t", *_POLAR, "p"), "(v, omega)", _POLAR, _POLAR,
                    lambda ref: (), lambda p, ref: [], _polar, _polar_coords, events=("singular",), start=_polar_start),
    "tv": Family("tv", ("e1", "e2", "e3", "xd", "vd"), ("t", "e1", "e2", "e3", "vd", "p"),
                 "(u1, u2)", ("e1", "e2", "e3"),
                 ("e1", "e2", "e3", "vd"), lambda ref: ("xd",) if ref == "heating" else ("xd", "vdx"),
                 lambda p, ref: refs.initial_state(ref, p), _tv, _tv_coords),
    "dfl": Family("dfl", (*_DFL, "xi"), ("t", *_DFL, "p"), "(u1, u2) = (x'', y'') (section 2.3)", _DFL, _DFL,
                  lambda ref: ("xi",), lambda p, ref: [p["xi0"]], _dfl, _dfl_coords, branch_params=("sx", "sy"),
                  start=_dfl_start),
})

#: named stop events a family may list, each ``event(t, y)`` crossing zero downwards when it happens
EVENTS: Mapping[str, Callable] = MappingProxyType({
    "singular": lambda t, y: math.hypot(y[0], y[1]) - R_MIN,
})


def closed_loop(s, t, y) -> tuple[Any, Any, list, dict]:
    """(v, omega, aux_rates, coordinates) of the run set-up ``s`` at state ``y``.

    ``y`` is one state, shape (n,), or a batch, shape (n, N); one state is evaluated on Python
    floats (the scalar fast paths of :mod:`pputils.kinematics` and :mod:`pputils.performance`).
    """
    if np.ndim(y) == 1:
        return FAMILIES[s.law.family].evaluate(s, float(t), y.tolist(), True)
    return FAMILIES[s.law.family].evaluate(s, t, y, False)
