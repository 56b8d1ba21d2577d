"""How much lateral error a chapter-4 reference can still remove: a bound, and what it proves.

Every chapter-4 law sets ``u1 = -k1 e1``, so ``v = v_d cos e3 + k1 e1`` (4.1), and with
``theta_d = 0`` the robot's lateral position (the goal frame's y) moves as
``y' = v sin theta = -v sin e3``. Each law's Lyapunov function V >= 0 dissipates at least
``a e1^2 + c sin^2 e3`` (its claimed V', which the verification appendix confirms symbolically,
and ``tan^2 x >= x^2 >= sin^2 x``; :func:`dissipation`). By Cauchy-Schwarz, for t > T,

    |y(t) - y(T)| <= int_T^t |v_d| |sin e3| + k1 |e1| |sin e3|
                  <= W(T) sqrt(V(T)) + K V(T) / 2,    W(T)^2 = int_T^inf v_d^2 / c,  K = max k1 / sqrt(a c)

(with X = int a e1^2 and Y = int c sin^2 e3, X + Y <= V(T): sqrt(Y) <= sqrt(V) and sqrt(XY) <= V/2).

With the damped oscillator (4.8)-(4.9) the reference's future does not depend on the robot: its
energy ``E = (v_d^2 + kN^2 x_d^2)/2`` falls as ``E' = -kd v_d^2``, so int_T^inf v_d^2 = E(T)/kd, and
for (4.2), whose schedule (4.10)-(4.11) makes ``c = 2 zeta sqrt(b) |v_d|``, W^2 is the reference's
remaining travel int |v_d| over ``2 zeta sqrt(b)``. So at every time T of a run the bound
:func:`reach` is known, and ``|y(T)| - reach(T) > 0`` proves that the robot's lateral error never
falls below that value, whatever the horizon: :func:`residual`. With the heating function (4.4)
the reference moves as long as e2 != 0 and no such bound exists; :func:`reach` then bounds the
motion up to the end of the run only (a check of the theorem on the run, not a certificate).
Those runs converge, but no faster than a power of time (:func:`decay_exponent`): at the goal the
lateral error's rate has no linear part, whatever the law's gains
(:func:`pputils.verification.symbolic.lateral_linear_part`), so the goal cannot be exponentially stable.
"""
from __future__ import annotations

import numpy as np

from .. import performance as pf
from ..simulation import SimulationResult

__all__ = ["dissipation", "reach", "residual", "remaining_travel", "decay_exponent"]


def dissipation(law: str, p: dict, t, vd) -> tuple:
    """(a, c, K): V' <= -a e1^2 - c sin^2 e3 for law ``law`` and K = max_{s >= t} k1 / sqrt(a c)."""
    if law == "4.2" and "zeta" in p:  # schedule (4.10)-(4.11): k1 = k3 = 2 zeta sqrt(b) |v_d|, k2bar = b
        k = 2.0 * p["zeta"] * np.sqrt(p["b"]) * np.abs(vd)
        return k * p["b"], k, 1.0 / np.sqrt(p["b"])
    k1 = p["k1"]
    if law == "4.2":
        a, c = k1 * p["k2bar"], p["k3"]                       # (4.7)
    elif law == "4.13":
        a, c = k1, p["k3"]                                    # (4.14)
    elif law == "4.17":
        a, c = k1 * p["k2"], p["k3"]                          # (4.18): tan^2 e3 >= sin^2 e3
    elif law == "4.20":
        a, c = k1 * p["k2"], p["k3"] / p["rho_bar"] ** 3      # (4.21): tan^2(e3/rb) >= sin^2 e3 / rb^2
    elif law == "4.23":                                       # (4.24), rho(s) <= rho(t) for s >= t
        a, c = k1 * p["k2"], p["k3"] / pf.rho(t, p["rho0"], p["rho_inf"], p["l"]) ** 3
    else:
        raise ValueError(f"law {law!r}: the bound covers the chapter-4 laws 4.2, 4.13, 4.17, 4.20, 4.23")
    return a, c, k1 / np.sqrt(a * c)


def remaining_travel(xd, vd, kd: float, kn2: float):
    """int_0^inf |v_d| dt of the free oscillator (4.9) from the state (x_d, v_d), exactly.

    Underdamped, as (4.8) requires (kd < 2 kN): the velocity vanishes every pi/w, and between
    two zeros x_d moves monotonically, from one extreme to the next, -q times it.
    """
    s, w = kd / 2, np.sqrt(kn2 - kd**2 / 4)
    q = np.exp(-s * np.pi / w)
    B = (-kn2 * xd - s * vd) / w                              # v(t) = e^{-st} (vd cos wt + B sin wt)
    t1 = np.mod(np.arctan2(-vd, B), np.pi) / w                # first zero of v
    x1 = np.exp(-s * t1) * (xd * np.cos(w * t1) + (vd + s * xd) / w * np.sin(w * t1))
    return np.abs(x1 - xd) + np.abs(x1) * (1 + q) / (1 - q)


def reach(res: SimulationResult) -> np.ndarray:
    """At each sample time T of a chapter-4 run, the most |y(t) - y(T)| can be for any t > T
    (oscillator), or for T < t <= the run's end (heating: the reference's motion after the run is unknown)."""
    p, vd, V = res.params, res.coords["vd"], np.maximum(res.V, 0.0)
    a, c, K = dissipation(res.law, p, res.t, vd)
    if res.reference == "oscillator":
        if res.law == "4.2" and "zeta" in p:
            W2 = remaining_travel(res.coords["xd"], vd, p["kd"], p["kn2"]) / (2 * p["zeta"] * np.sqrt(p["b"]))
        else:
            W2 = 0.5 * (vd**2 + p["kn2"] * res.coords["xd"] ** 2) / (p["kd"] * c)
    else:
        f = vd**2 / c                                         # (the schedule of (4.2) is the oscillator's)
        seg = 0.5 * (f[1:] + f[:-1]) * np.diff(res.t)         # trapezoid, from the end backwards
        W2 = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        K = np.maximum.accumulate(np.broadcast_to(K, vd.shape)[::-1])[::-1]
    return np.sqrt(W2 * V) + K * V / 2


def residual(res: SimulationResult) -> dict:
    """What an oscillator run proves about every later time: ``bound`` = max_T (|y(T)| - reach(T)),
    a lower bound of |y(t)| for all t after ``t`` (m); ``a_priori``: the same at T = 0, from the
    start and the gains alone. A positive bound means the robot never reaches the goal."""
    if res.reference != "oscillator":
        raise ValueError("the heating function (4.4) keeps the reference moving while e2 != 0: "
                         "no bound holds for all time (reach() bounds the run itself)")
    xg, yg, thg = res.goal
    y = np.cos(thg) * (res.y - yg) - np.sin(thg) * (res.x - xg)  # lateral position in the goal frame
    L = np.abs(y) - reach(res)
    i = int(np.argmax(L))
    return {"bound": float(max(L[i], 0.0)), "t": float(res.t[i]), "a_priori": float(max(L[0], 0.0)),
            "final_y": float(abs(y[-1]))}


def decay_exponent(res: SimulationResult, start: float = 25.0, tol: float = 0.01) -> dict:
    """How fast a run's pose error falls, as a power of time: its peak over each window [T, 2T]
    (T = ``start``, 2 ``start``, ... up to the run's end) fitted as ``c T^-p`` (least squares in log-log).

    With the heating function (4.4) no chapter-4 law converges exponentially
    (:func:`pputils.verification.symbolic.lateral_linear_part`); this measures what it does instead.

    Parameters
    ----------
    res : SimulationResult
        A run of at least 4 ``start`` seconds.
    start : float
        The first window's start (s), after the transient.
    tol : float
        The pose error (m) whose time ``t_tol`` is extrapolated (the book's goal tolerance).

    Returns
    -------
    dict
        ``p`` and ``c``; ``windows``: the ``(T, peak)`` fitted; ``p_last``: the exponent between
        the last two windows; ``t_tol``: the time at which the error would reach ``tol`` at that
        last pace (an extrapolation; None unless p_last > 0).

    Raises
    ------
    ValueError
        The run is shorter than 4 ``start``: fewer than two windows to fit.
    """
    t, e = res.t, res.goal_error
    windows, T = [], float(start)
    while 2 * T <= t[-1] + 1e-9:
        windows.append((T, float(e[(t >= T) & (t <= 2 * T)].max())))
        T *= 2
    if len(windows) < 2:
        raise ValueError(f"decay_exponent needs a run of at least 4 start = {4 * start:g} s, got {t[-1]:g} s")
    slope, icpt = np.polyfit(np.log([w[0] for w in windows]), np.log([w[1] for w in windows]), 1)
    (T0, e0), (T1, e1) = windows[-2:]
    last = float(np.log(e0 / e1) / np.log(T1 / T0))
    return {"p": float(-slope), "c": float(np.exp(icpt)), "windows": windows, "p_last": last,
            "t_tol": T1 * (e1 / tol) ** (1 / last) if last > 0 else None}
