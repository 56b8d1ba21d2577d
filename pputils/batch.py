"""Many closed-loop simulations at once: one law, a batch of initial poses.

:func:`simulate_batch` integrates N copies of the closed loop of :func:`pputils.simulate`
side by side, as arrays of shape (n, N): the law functions of :mod:`pputils.laws` are
numpy-elementwise and :func:`pputils.simulation.closed_loop` accepts such a batch. It
returns per-pose summaries (time to the goal, smallest margin to each bound, final
error), not trajectories, which is what a Monte Carlo study needs.

Integrator
    Dormand-Prince 5(4) with one step size shared by the whole batch: the step is
    accepted when the worst scaled local error over the active poses is <= 1 (error
    norm: the RMS over the state of err_i / (atol_i + rtol |y_i|), as in ``solve_ivp``).
    The step is capped at ``dt`` so that the goal crossing used for the time to the goal
    is interpolated over short intervals. A pose leaves the batch ("freezes") as soon as
    it stops for one of the reasons :func:`pputils.simulate` stops for, so the cost
    falls as the poses settle. The default tolerances were chosen by measurement
    (``bench/run.py`` and ``tests/test_batch.py``): against :func:`pputils.simulate` the
    times to the goal agree to a few milliseconds.

Per-pose parameters
    A default that depends on the initial pose (``rho0_r = 2 r0`` of (3.16), ``rho0`` of
    (3.5) and (2.19), ``xd0`` of the oscillator) is resolved for each pose by
    :func:`pputils.simulation.prepare` and handed to the law as an array of shape (N,).
    The DFL laws pick the branch of T_b (2.6) from the sign of each e_i(0), which is a
    Python branch in the law: the batch is split into groups of equal signs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .kinematics import wrap
from .laws import get_law
from .simulation import R_MIN, Setup, closed_loop, prepare

__all__ = ["simulate_batch", "BatchResult"]

#: default relative / absolute tolerance of the batch integrator (see the module docstring)
RTOL = 1e-6
ATOL = 1e-9
#: default cap on the step size, s
DT_MAX = 0.02
#: smallest step before a pose whose right-hand side stays non-finite is given up
H_MIN = 1e-10

# Dormand-Prince 5(4) tableau (Dormand & Prince 1980): nodes C, stage weights A,
# 5th-order weights B (the FSAL row of A) and the difference E between the 5th- and
# 4th-order weights, which estimates the local error.
_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0)
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
)
_B = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)
_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)

#: why a pose stopped (``BatchResult.status``)
STATUSES = ("t_final", "goal", "singular", "violated", "failed")


@dataclass
class BatchResult:
    """Per-pose summary of a batch of simulations (N poses).

    Attributes
    ----------
    law : str
        Law key.
    t_end : float
        Simulated horizon (the ``t_final`` used).
    reached : ndarray of bool, (N,)
        ``final_error < stop_tol``: the pose ended within ``stop_tol`` of the goal.
    time_to_goal : ndarray of float, (N,)
        First time the goal error falls below ``tol`` (linear interpolation between
        integration steps, as :meth:`SimulationResult.time_to_goal` does between samples);
        nan where it never does.
    min_margin : dict of ndarray
        For each bounded coordinate, the smallest of (value - lower, upper - value) over the
        accepted steps (including t = 0); <= 0 means the bound was crossed.
    violated : dict of ndarray of bool
        For each bounded coordinate, whether it reached its bound (or the right-hand side
        became non-finite inside the barrier and the pose was given up).
    final_error : ndarray, (N,)
        Goal error at the time the pose stopped: distance to the goal position plus the
        |heading error| (position only for the DFL laws, which do not regulate the heading).
    final_state : ndarray, (N, n)
        Integrated state at the stop, pose in the *goal* frame (x, y, theta) then the law's
        own states (DFL: xi; chapter 4: the reference generator).
    t_stop : ndarray, (N,)
        Time each pose stopped (t_end unless it settled, became singular or failed).
    status : ndarray of str, (N,)
        ``"goal"`` (at rest at the goal within ``stop_tol``, as in :func:`simulate`),
        ``"singular"`` (polar laws: r < R_MIN), ``"violated"`` (a bound was crossed),
        ``"failed"`` (non-finite right-hand side outside any bound) or ``"t_final"``.
    n_steps : int
        Accepted shared steps.
    """

    law: str
    t_end: float
    reached: np.ndarray
    time_to_goal: np.ndarray
    min_margin: dict
    violated: dict
    final_error: np.ndarray
    final_state: np.ndarray
    t_stop: np.ndarray = field(default_factory=lambda: np.zeros(0))
    status: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype="<U8"))
    n_steps: int = 0


# ----------------------------------------------------------------------------- set-up

def _prepare_all(law, q0s: np.ndarray, goal, reference, t_final, params) -> list[Setup]:
    setups = []
    for i, q0 in enumerate(q0s):
        try:
            setups.append(prepare(law, q0, goal, reference, t_final, **params))
        except ValueError as exc:
            raise ValueError(f"q0s[{i}] = {tuple(float(v) for v in q0)}: {exc}") from None
    return setups


def _merge(setups: list[Setup]) -> Setup:
    """One Setup for a group: parameters equal across the group stay floats, the others become arrays."""
    first = setups[0]
    p = {}
    for name, value in first.p.items():
        values = np.array([s.p[name] for s in setups])
        p[name] = value if np.all(values == value) else values
    y0 = np.stack([s.y0 for s in setups], axis=1)
    return Setup(first.law, first.reference, p, first.goal, first.q0, y0, first.t_final)


def _groups(setups: list[Setup]) -> list[np.ndarray]:
    """Indices of poses that can share one vectorized evaluation (DFL: same signs of e(0))."""
    if setups[0].law.family != "dfl":
        return [np.arange(len(setups))]
    keys = np.array([2 * (s.p["sx"] > 0) + (s.p["sy"] > 0) for s in setups])
    return [np.flatnonzero(keys == k) for k in np.unique(keys)]


def _subset(s: Setup, idx: np.ndarray) -> Setup:
    p = {k: (v[idx] if isinstance(v, np.ndarray) else v) for k, v in s.p.items()}
    return Setup(s.law, s.reference, p, s.goal, s.q0, s.y0[:, idx], s.t_final)


# ----------------------------------------------------------------------------- evaluation

def _rates(s: Setup, t: float, y: np.ndarray):
    """Right-hand side of the batch and the law's coordinates: (dy (n, M), v, omega, coords)."""
    v, w, aux, coords = closed_loop(s, t, y)
    dy = np.empty_like(y)
    dy[0] = v * np.cos(y[2])
    dy[1] = v * np.sin(y[2])
    dy[2] = w
    for i, a in enumerate(aux):
        dy[3 + i] = a
    return dy, v, w, coords


def _goal_error(s: Setup, y: np.ndarray) -> np.ndarray:
    err = np.hypot(y[0], y[1])
    return err + np.abs(wrap(y[2])) if s.law.regulates_heading else err


def _settled(s: Setup, y, v, w, err, stop_tol: float) -> np.ndarray:
    """Vectorized :func:`pputils.simulation._settled` < 0."""
    if s.law.regulates_heading:
        return np.maximum(err, np.abs(v) + np.abs(w)) < stop_tol
    return np.maximum(err, np.abs(v)) < stop_tol


def _margins(s: Setup, t: float, coords: dict) -> dict:
    if s.law.bounds is None:
        return {}
    out = {}
    for name, (lo, hi) in s.law.bounds(t, s.p).items():
        c = coords[name]
        out[name] = np.minimum(c - lo, hi - c)
    return out


# ----------------------------------------------------------------------------- integration

def _run_group(s: Setup, t_final: float, tol: float, stop_tol: float, rtol: float, atol: float,
               dt_max: float) -> dict:
    n, N = s.y0.shape
    names = list(s.law.bounds(0.0, s.p)) if s.law.bounds is not None else []
    out = {
        "ttg": np.full(N, np.nan), "t_stop": np.full(N, t_final), "status": np.full(N, "t_final", dtype="<U8"),
        "final": s.y0.T.copy(), "margin": {k: np.full(N, np.inf) for k in names},
        "violated": {k: np.zeros(N, dtype=bool) for k in names}, "n_steps": 0,
    }
    atol_vec = np.full((n, 1), atol)
    atol_vec[:2] = min(atol, 1e-12)  # the position shrinks to ~stop_tol: keep it relatively accurate

    active = np.arange(N)
    cur = s
    y = s.y0.copy()
    t = 0.0
    k1, v, w, coords = _rates(cur, t, y)
    err = _goal_error(cur, y)
    out["ttg"][err < tol] = 0.0
    for name, m in _margins(cur, t, coords).items():
        out["margin"][name] = np.minimum(out["margin"][name], m)

    h = min(dt_max, 0.01 * t_final)
    while active.size and t < t_final:
        h = min(h, t_final - t)
        ks = [k1]
        for i in range(1, 6):
            yi = y + h * sum(a * k for a, k in zip(_A[i], ks))
            ks.append(_rates(cur, t + _C[i] * h, yi)[0])
        y_new = y + h * sum(b * k for b, k in zip(_B, ks) if b)
        k7, v_new, w_new, coords_new = _rates(cur, t + h, y_new)
        ks.append(k7)
        e = h * sum(c * k for c, k in zip(_E, ks) if c)
        scale = atol_vec + rtol * np.maximum(np.abs(y), np.abs(y_new))
        enorm = np.sqrt(np.mean((e / scale) ** 2, axis=0))
        bad = ~np.isfinite(enorm)
        if bad.any():
            if h > H_MIN:
                h *= 0.25
                continue
            # give up the poses that stay non-finite at the smallest step
            _freeze(out, active[bad], y[:, bad], t, "failed")
            keep = ~bad
            active, y, k1, err = active[keep], y[:, keep], k1[:, keep], err[keep]
            cur = _subset(s, active)
            coords = {k: np.asarray(c)[keep] if np.ndim(c) else c for k, c in coords.items()}
            continue
        emax = float(enorm.max())
        if emax > 1.0:
            h *= max(0.2, 0.9 * emax ** -0.2)
            continue
        # accepted
        t_new = t + h
        out["n_steps"] += 1
        err_new = _goal_error(cur, y_new)
        first = np.isnan(out["ttg"][active]) & (err_new < tol)
        if first.any():
            e0, e1 = err[first], err_new[first]
            out["ttg"][active[first]] = t + h * (e0 - tol) / (e0 - e1)
        stop = np.zeros(active.size, dtype=bool)
        why = np.full(active.size, "", dtype="<U8")
        for name, m in _margins(cur, t_new, coords_new).items():
            out["margin"][name][active] = np.minimum(out["margin"][name][active], m)
            crossed = ~(m > 0)
            out["violated"][name][active[crossed]] = True
            why[crossed & ~stop] = "violated"
            stop |= crossed
        if s.law.family == "polar":
            sing = (np.hypot(y_new[0], y_new[1]) < R_MIN) & ~stop
            why[sing] = "singular"
            stop |= sing
        goal = _settled(cur, y_new, v_new, w_new, err_new, stop_tol) & ~stop
        why[goal] = "goal"
        stop |= goal
        t, y, k1, err, coords = t_new, y_new, k7, err_new, coords_new
        if stop.any():
            idx = active[stop]
            out["status"][idx] = why[stop]
            out["t_stop"][idx] = t
            out["final"][idx] = y[:, stop].T
            keep = ~stop
            active, y, k1, err = active[keep], y[:, keep], k1[:, keep], err[keep]
            coords = {k: np.asarray(c)[keep] if np.ndim(c) else c for k, c in coords.items()}
            if active.size:
                cur = _subset(s, active)
        h *= min(5.0, 0.9 * max(emax, 1e-10) ** -0.2)
        h = min(h, dt_max)
    out["final"][active] = y.T
    return out


def _freeze(out: dict, idx: np.ndarray, y: np.ndarray, t: float, status: str) -> None:
    out["status"][idx] = status
    out["t_stop"][idx] = t
    out["final"][idx] = y.T


# ----------------------------------------------------------------------------- API

def simulate_batch(law, q0s, t_final: float | None = None, goal=(0.0, 0.0, 0.0), reference: str | None = None, *,
                   dt: float = DT_MAX, stop_tol: float = 1e-3, tol: float = 0.01, rtol: float = RTOL,
                   atol: float = ATOL, **params) -> BatchResult:
    """Simulate ``law`` from each pose of ``q0s`` (shape (N, 3)) and summarize each run.

    Parameters
    ----------
    law : str or Law
        Law key (``"3.16"``) or :class:`~pputils.laws.Law`.
    q0s : array_like, (N, 3)
        Initial poses (x0, y0, theta0) in the world frame.
    t_final, goal, reference, **params
        As for :func:`pputils.simulate`; the parameters are resolved per pose, so a default
        such as rho0_r = 2 r0 (Fig. 3.10) follows each pose.
    dt : float
        Largest integration step (s).
    stop_tol : float
        A pose stops when it is at rest at the goal, as in :func:`pputils.simulate`:
        goal error < stop_tol and |v| + |omega| < stop_tol (DFL: position error and |v|).
    tol : float
        Goal-error threshold of ``time_to_goal`` (the default of
        :meth:`SimulationResult.time_to_goal`).
    rtol, atol : float
        Tolerances of the shared-step Dormand-Prince 5(4) integrator.

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        For ``q0s`` of the wrong shape, or naming the index of the first infeasible pose
        (``q0s[i] = ...: <reason>``), or a bad parameter.
    """
    law = get_law(law)
    q0s = np.asarray(q0s, dtype=float)
    if q0s.ndim != 2 or q0s.shape[1] != 3 or q0s.shape[0] == 0:
        raise ValueError(f"q0s must have shape (N, 3) with N >= 1, got {q0s.shape}")
    for name, value in (("dt", dt), ("stop_tol", stop_tol), ("tol", tol), ("rtol", rtol), ("atol", atol)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} must be a positive finite number")
    setups = _prepare_all(law, q0s, goal, reference, t_final, params)
    t_end = setups[0].t_final
    N, n = q0s.shape[0], setups[0].y0.size
    names = list(law.bounds(0.0, setups[0].p)) if law.bounds is not None else []
    ttg, t_stop = np.full(N, np.nan), np.full(N, t_end)
    status = np.full(N, "t_final", dtype="<U8")
    final = np.empty((N, n))
    margin = {k: np.full(N, np.inf) for k in names}
    violated = {k: np.zeros(N, dtype=bool) for k in names}
    n_steps = 0
    for idx in _groups(setups):
        g = _run_group(_merge([setups[i] for i in idx]), t_end, tol, stop_tol, rtol, atol, dt)
        ttg[idx], t_stop[idx], status[idx], final[idx] = g["ttg"], g["t_stop"], g["status"], g["final"]
        for k in names:
            margin[k][idx], violated[k][idx] = g["margin"][k], g["violated"][k]
        n_steps += g["n_steps"]
    probe = Setup(law, setups[0].reference, setups[0].p, setups[0].goal, setups[0].q0, final.T, t_end)
    final_error = _goal_error(probe, final.T)
    return BatchResult(law=law.key, t_end=t_end, reached=final_error < stop_tol, time_to_goal=ttg,
                       min_margin=margin, violated=violated, final_error=final_error, final_state=final,
                       t_stop=t_stop, status=status, n_steps=n_steps)
