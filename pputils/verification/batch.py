"""Many closed-loop simulations at once: one law, a batch of initial poses.

:func:`simulate_batch` integrates N copies of the closed loop of :func:`pputils.simulate`
side by side, as arrays of shape (n, N): the law functions of :mod:`pputils.laws` are
numpy-elementwise and :func:`pputils.families.closed_loop` accepts such a batch. It
returns per-pose summaries (time to the goal, smallest margin to each bound, final
error), not trajectories, which is what a Monte Carlo study needs.

Integrator
    Dormand-Prince 5(4) with an adaptive step *per pose*, all poses advanced side by side
    in one array operation per stage (each pose has its own time t_i and step h_i, which
    the law functions accept elementwise). A pose's step is accepted when its scaled
    local error is <= 1 (error norm: the RMS over the state of err_k / (atol_k + rtol |y_k|),
    as in ``solve_ivp``) and resized by the usual factor 0.9 err^(-1/5), within [0.2, 5].
    A step whose right-hand side is not finite (a stage outside a barrier) is cut by 4.
    The goal error is sampled on the output grid t = k dt of :func:`pputils.simulate`
    (cubic Hermite interpolation inside a step), so that the time to the goal is found
    the way :meth:`~pputils.SimulationResult.time_to_goal` finds it. A pose leaves the batch ("freezes") as soon as
    it stops for one of the reasons :func:`pputils.simulate` stops for, so the cost
    falls as the poses settle. The default tolerances were chosen by measurement
    (``bench/run.py`` and ``tests/test_batch.py``): against :func:`pputils.simulate` the
    times to the goal agree to a few milliseconds.

Work budget
    A batch costs time in two ways: a fixed price per iteration of the stepping loop (six
    right-hand-side calls on small arrays, whatever the number of poses) and a price per
    *pose-step* (one trial step of one running pose). One budget covers both, for the whole
    batch: ``max_work`` (:data:`~pputils.verification.batch.MAX_WORK`) pose-steps, where an iteration also
    counts :data:`LOOP_WORK` pose-steps, so that the run time is bounded whatever the number of
    poses (~12 s on 2 quiet cores, ~22 s on 2 loaded ones, when spent). ``max_steps`` caps the iterations alone
    (default :data:`~pputils.verification.batch.MAX_STEPS`, what ``max_work`` allows), and a stall check
    starts after :data:`STALL_AFTER` iterations. A spent budget ends the batch with a
    :class:`~pputils.SimulationError` that names the budget, the slowest pose and the likely
    cause; its ``result`` is the :class:`BatchResult` so far (the poses still running have
    status ``"budget"``). The horizon, the start distances and the output grid t_final / dt
    have the limits of :func:`pputils.simulate`.

Per-pose parameters
    A default that depends on the initial pose (``rho0_r = 2 r0`` of (3.16), ``rho0`` of
    (3.5) and (2.19), ``xd0`` of the oscillator) is resolved for each pose by
    :func:`pputils.simulation.prepare` and handed to the law as an array of shape (N,).
    The DFL laws pick the branch of T_b (2.6) from the sign of each e_i(0), which is a
    Python branch in the law: the batch is split into groups of equal signs.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from typing import Mapping

import numpy as np

from .. import checks
from ..families import FAMILIES, R_MIN, closed_loop
from ..kinematics import goal_error, unicycle
from ..registry import get_law
from ..simulation import BoundViolation, Setup, SimulationError, prepare

#: polar laws: interior stages closer than this to the goal are left out of the margins (the
#: polar angles of a trial point that close are meaningless; simulate() stops at R_MIN by an event)
R_STAGE = 1e-9

__all__ = ["simulate_batch", "BatchResult"]

#: default relative / absolute tolerance of the batch integrator (see the module docstring)
RTOL = 1e-6
ATOL = 1e-9
#: first and largest integration step, s
H0 = 1e-3
H_MAX = 0.1
#: smallest step before a pose whose right-hand side stays non-finite is given up
H_MIN = 1e-10
#: the price of one iteration of the stepping loop, in pose-steps, i.e. its fixed price (six right-hand-side
#: calls on small arrays, ~0.6 ms on 2 loaded cores) over the price of one pose-step (~2 us); measured
#: with 1 and 512 stiff poses of (4.20) (closing note of issue 16)
LOOP_WORK = 250
#: work budget of one batch in pose-steps, i.e. trial steps summed over the running poses (a pose that
#: has stopped costs nothing), plus LOOP_WORK for each iteration of the loop. It bounds the run time
#: whatever the number of poses. Measured on 2026-12-20 on this project's 2-core machine, quiet: one
#: stiff pose of (4.20) spends 5e6 in 38 s (1.9 ms an iteration), over the 30 s every run must end
#: within, so the default is 3e6 (~23 s). The largest use measured is the Monte Carlo study's chunk of
#: 500 poses of (2.19): 2.7e6 (8,234 iterations over its four sign groups); the other bounded laws
#: use at most 2.3e6 per 1,000 poses (4.17 with heating).
MAX_WORK = 3_000_000
#: largest output grid (every grid point of every pose is visited in Python)
MAX_SAMPLES = 100_000
#: the price of one pose-step of a custom law that is called once per point (written with
#: :mod:`math`, it refuses arrays), in pose-steps of a law that takes arrays: measured ~80x
#: (a Python call and a parameter dict per point and stage), so such a batch spends its budget
#: 80 times faster and ends in about the same time (3,000 poses of such a law: 10 s)
POINT_WORK = 80
#: largest number of iterations of the stepping loop of one batch (what MAX_WORK allows)
MAX_STEPS = MAX_WORK // LOOP_WORK
#: iterations after which the stall (pace) check of the batch starts
STALL_AFTER = 1000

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

#: why a pose stopped (``BatchResult.status``); "budget": still running when the work budget was spent
STATUSES = ("t_final", "goal", "singular", "violated", "failed", "budget")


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
        Settling time, as :meth:`~pputils.SimulationResult.time_to_goal` defines it: the time after
        which the goal error stays below ``tol`` up to the stop, found on the same output
        grid t = k dt (plus the stop time) with the same linear interpolation; nan where
        the error is not below ``tol`` at the stop.
    min_margin : dict of ndarray
        For each bounded coordinate, the smallest of (value - lower, upper - value) over the
        ends and the interior stages of the accepted steps (and t = 0); <= 0 means the
        bound was crossed.
    violated : dict of ndarray of bool
        For each bounded coordinate, whether it reached its bound (or the right-hand side
        became non-finite inside the barrier and the pose was given up).
    final_error : ndarray, (N,)
        Goal error at the time the pose stopped: distance to the goal position plus the
        ``|heading error|`` (position only for the DFL laws, which do not regulate the heading).
    final_state : ndarray, (N, n)
        Integrated state at the stop, pose in the *goal* frame (x, y, theta) then the law's
        own states (DFL: xi; chapter 4: the reference generator).
    t_stop : ndarray, (N,)
        Time each pose stopped (t_end unless it settled, became singular or failed).
    status : ndarray of str, (N,)
        ``"goal"`` (at rest at the goal within ``stop_tol``, as in :func:`~pputils.simulate`),
        ``"singular"`` (polar laws: r < R_MIN), ``"violated"`` (a bound was crossed, or the
        step size collapsed with the pose pressed against a bound, as :func:`~pputils.simulate`
        reports it), ``"failed"`` (non-finite right-hand side elsewhere), ``"t_final"``, or
        ``"budget"`` (still running when the work budget was spent: only in the ``result`` of
        the :class:`~pputils.SimulationError` that reports it).
    n_steps : int
        Iterations of the vectorized stepping loop in which some pose accepted its step.
    n_work : int
        Work spent, in pose-steps: trial steps summed over the running poses, plus
        :data:`LOOP_WORK` per iteration (see ``max_work``).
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
    n_work: int = 0


# ----------------------------------------------------------------------------- set-up

def _prepare_all(law, q0s: np.ndarray, goal, reference, t_final, params) -> list[Setup]:
    setups = []
    for i, q0 in enumerate(q0s):
        try:
            setups.append(prepare(law, q0, goal, reference, t_final, **params))
        except ValueError as exc:
            # from exc.__cause__: keeps the chain to a bug in a custom law's function
            raise ValueError(f"q0s[{i}] = {tuple(float(v) for v in q0)}: {exc}") from exc.__cause__
    return setups


def merge(setups: list[Setup]) -> Setup:
    """One Setup for a group: parameters equal across the group stay floats, the others become arrays."""
    first = setups[0]
    p = {}
    for name, value in first.p.items():
        values = np.array([s.p[name] for s in setups])
        p[name] = value if np.all(values == value) else values
    y0 = np.stack([s.y0 for s in setups], axis=1)
    return Setup(first.law, first.reference, p, first.goal, first.q0, y0, first.t_final)


def branch_groups(setups: list[Setup]) -> list[np.ndarray]:
    """Indices of poses that can share one vectorized evaluation (DFL: same signs of e(0))."""
    names = FAMILIES[setups[0].law.family].branch_params
    if not names:
        return [np.arange(len(setups))]
    keys = [tuple(s.p[n] > 0 for n in names) for s in setups]
    return [np.array([i for i, k in enumerate(keys) if k == key]) for key in sorted(set(keys))]


def _subset(s: Setup, idx: np.ndarray) -> Setup:
    p = {k: (v[idx] if isinstance(v, np.ndarray) else v) for k, v in s.p.items()}
    return Setup(s.law, s.reference, p, s.goal, s.q0, s.y0[:, idx], s.t_final)


# ----------------------------------------------------------------------------- evaluation

def _rates(s: Setup, t: float, y: np.ndarray):
    """Right-hand side of the batch and the law's coordinates: (dy (n, M), v, omega, coords)."""
    v, w, aux, coords = closed_loop(s, t, y)
    dy = np.empty_like(y)
    dy[0], dy[1], dy[2] = unicycle(y[2], v, w)
    for i, a in enumerate(aux):
        dy[3 + i] = a
    return dy, v, w, coords


def _goal_error(s: Setup, y: np.ndarray) -> np.ndarray:
    return goal_error(y[0], y[1], y[2], s.law.regulates_heading)


def _settled(s: Setup, y, v, w, err, stop_tol: float) -> np.ndarray:
    """Vectorized goal event of :func:`pputils.simulation._goal_event` < 0."""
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
               dt: float, budget: dict) -> dict:
    """Integrate one group; every pose has its own time and step, advanced side by side.

    ``budget`` holds the batch's limits and what the groups run so far spent
    (``max_steps``, ``max_work``, ``loops``, ``work``); this group adds to the counts. When a
    budget is spent the poses still running are recorded with status "budget" and
    ``out["exhausted"]`` holds the error message and time of the slowest pose.
    """
    n, N = s.y0.shape
    names = list(s.law.bounds(0.0, s.p)) if s.law.bounds is not None else []
    events = FAMILIES[s.law.family].events
    out = {
        "ttg": np.full(N, np.nan), "t_stop": np.full(N, t_final), "status": np.full(N, "t_final", dtype="<U8"),
        "final": s.y0.T.copy(), "margin": {k: np.full(N, np.inf) for k in names},
        "violated": {k: np.zeros(N, dtype=bool) for k in names}, "n_steps": 0, "n_loops": 0,
        "n_work": 0, "exhausted": None,
    }
    atol_vec = np.full((n, 1), atol)
    atol_vec[:2] = min(atol, 1e-12)  # the position shrinks to ~stop_tol: keep it relatively accurate

    cur = s
    # per-pose integration state, all indexed like ``idx`` (the poses still running)
    idx = np.arange(N)
    t = np.zeros(N)
    y = s.y0.copy()
    k1, _, _, coords = _rates(cur, t, y)
    err = _goal_error(cur, y)
    out["ttg"][err < tol] = 0.0  # settled from the start unless the error rises to tol later
    for name, m in _margins(cur, t, coords).items():
        out["margin"][name] = np.minimum(out["margin"][name], m)
    h = np.full(N, H0)
    j = np.ones(N, dtype=np.int64)  # next sample j * dt of the output grid (the grid of SimulationResult)
    err_grid = err.copy()  # goal error at the last sample of the output grid, and its time
    t_grid = np.zeros(N)

    max_steps, max_work = budget["max_steps"], budget["max_work"]
    per_point = getattr(s.law.control, "per_point", None)  # custom laws: True once called point by point
    while idx.size:
        price = POINT_WORK if per_point is not None and per_point() else 1
        loops = budget["loops"] + out["n_loops"]
        spent = None
        if loops >= max_steps:
            spent = "steps"
        elif budget["work"] + out["n_work"] + price * idx.size + LOOP_WORK > max_work:
            spent = "work"
        # pace check, as in simulate(): a twentieth of the budget spent with the slowest running
        # pose at a pace that would need over 100 budgets is a stall
        elif out["n_loops"] > min(STALL_AFTER, max_steps // 20) and out["n_loops"] * t_final > 100.0 * max_steps * t.min():
            spent = "stalled"
        if spent is not None:
            out["exhausted"] = _out_of_budget(s, idx, t, h, t_final, budget, spent)
            out["status"][idx] = "budget"
            out["t_stop"][idx] = t
            out["final"][idx] = y.T
            out["ttg"][idx] = np.nan
            break
        out["n_loops"] += 1
        out["n_work"] += price * idx.size + LOOP_WORK
        h = np.minimum(h, t_final - t)
        ks = [k1]
        stage_margin = {}  # smallest margin over the interior stages (finer than the step ends)
        for i in range(1, 6):
            yi = y + h * sum(a * k for a, k in zip(_A[i], ks))
            ki, _, _, ci = _rates(cur, t + _C[i] * h, yi)
            ks.append(ki)
            for name, m in _margins(cur, t + _C[i] * h, ci).items():
                if "r" in ci:  # a trial stage may land across the goal, where gamma (3.1) flips by pi
                    m = np.where(ci["r"] < R_STAGE, np.inf, m)
                stage_margin[name] = np.fmin(stage_margin.get(name, np.inf), m)
        y_new = y + h * sum(b * k for b, k in zip(_B, ks) if b)
        k7, v_new, w_new, coords_new = _rates(cur, t + h, y_new)
        ks.append(k7)
        e = h * sum(c * k for c, k in zip(_E, ks) if c)
        scale = atol_vec + rtol * np.maximum(np.abs(y), np.abs(y_new))
        enorm = np.sqrt(np.mean((e / scale) ** 2, axis=0))
        finite = np.isfinite(enorm)
        ok = finite & (enorm <= 1.0)
        t_new = t + h
        if ok.any():
            out["n_steps"] += 1
        err_new = _goal_error(cur, y_new)
        # the goal error on the output grid inside (t, t + h] of each accepted step (cubic Hermite)
        look = ok.copy()
        while True:
            look &= j * dt <= t_new * (1 + 1e-12)
            if not look.any():
                break
            tg = j[look] * dt
            yg = _hermite(y[:3, look], y_new[:3, look], k1[:3, look], k7[:3, look], h[look], (tg - t[look]) / h[look])
            _sample(out["ttg"], idx[look], t_grid, err_grid, look, tg, _goal_error(cur, yg), tol)
            j[look] += 1
        # stop conditions of simulate(), checked at the end of each accepted step
        stop = np.zeros(idx.size, dtype=bool)
        why = np.full(idx.size, "", dtype="<U8")
        # at r < R_MIN the polar angles are undefined (simulate() stops there by an event, before
        # reading them): such a step ends the run as "singular" and its margins are not recorded
        sing = ok & (np.hypot(y_new[0], y_new[1]) < R_MIN) if "singular" in events else np.zeros_like(ok)
        valid = ok & ~sing
        for name, m in _margins(cur, t_new, coords_new).items():
            m = np.where(valid, m, np.inf)
            crossed = ~(m > 0)
            out["margin"][name][idx] = np.minimum(out["margin"][name][idx],
                                                  np.where(valid, np.fmin(m, stage_margin[name]), np.inf))
            out["violated"][name][idx[crossed]] = True
            why[crossed & ~stop] = "violated"
            stop |= crossed
        why[sing & ~stop] = "singular"
        stop |= sing
        goal = ok & _settled(cur, y_new, v_new, w_new, err_new, stop_tol) & ~stop
        why[goal] = "goal"
        stop |= goal
        done = ok & ~stop & (t_new >= t_final * (1 - 1e-12))
        why[done] = "t_final"
        failed = ~finite & (h <= H_MIN)
        why[failed] = "failed"
        if failed.any() and names:  # pressed against a bound (margin < 1e-6 of its width, as simulate()): crossed
            for name, m in _margins(cur, t, _rates(cur, t, y)[3]).items():
                lo, hi = cur.law.bounds(t, cur.p)[name]
                pressed = failed & ~stop & (m < 1e-6 * (hi - lo))
                out["violated"][name][idx[pressed]] = True
                why[pressed] = "violated"
        # advance the accepted poses, resize every step (standard controller, exponent 1/5)
        t = np.where(ok, t_new, t)
        y = np.where(ok, y_new, y)
        k1 = np.where(ok, k7, k1)
        err = np.where(ok, err_new, err)
        factor = np.where(finite, np.clip(0.9 * np.maximum(enorm, 1e-10) ** -0.2, 0.2, 5.0), 0.25)
        # near the goal, short steps: the at-rest condition may hold only briefly (simulate() catches it by an event)
        h = np.minimum(h * factor, np.where(err < 10 * stop_tol, dt, H_MAX))
        leave = stop | done | failed
        if leave.any():
            # the last sample of a run is its stop (as in SimulationResult), then the settling time is final
            last = leave & (t > t_grid)
            _sample(out["ttg"], idx[last], t_grid, err_grid, last, t[last], err[last], tol)
            gone = idx[leave]
            unsettled = gone[~(err_grid[leave] < tol)]
            out["ttg"][unsettled] = np.nan
            out["status"][gone] = why[leave]
            out["t_stop"][gone] = t[leave]
            out["final"][gone] = y[:, leave].T
            keep = ~leave
            idx, t, y, k1, err, err_grid, t_grid, h, j = (idx[keep], t[keep], y[:, keep], k1[:, keep], err[keep],
                                                           err_grid[keep], t_grid[keep], h[keep], j[keep])
            if idx.size:
                cur = _subset(s, idx)
    return out


def _out_of_budget(s: Setup, idx: np.ndarray, t: np.ndarray, h: np.ndarray, t_final: float, budget: dict,
                   spent: str) -> tuple[str, float]:
    """The message and time of the :class:`SimulationError` of a batch that spent its work budget.

    ``spent`` is "steps" (``max_steps`` iterations), "work" (``max_work`` pose-steps) or
    "stalled" (the pace check).
    """
    i = int(np.argmin(t))
    big = max(((k, v) for k, v in s.p.items() if k not in ("sx", "sy") and np.ndim(v) == 0),
              key=lambda kv: abs(kv[1]), default=None)
    largest = f" (largest parameter: {big[0]} = {big[1]:.3g})" if big is not None else ""
    what = {"steps": f"spent its work budget of max_steps = {budget['max_steps']} iterations of the stepping loop",
            "work": (f"spent its work budget of max_work = {budget['max_work']} pose-steps (trial steps summed "
                     f"over the running poses, plus {LOOP_WORK} for each iteration of the loop)"
                     + (f"; its law is called once per point (it refuses arrays), so each of its pose-steps "
                        f"counts {POINT_WORK}: written with numpy instead of math it runs ~{POINT_WORK} times faster"
                        if getattr(s.law.control, "per_point", lambda: False)() else "")),
            "stalled": (f"stalled (at its pace the slowest pose would need over 100 times the budget of "
                        f"max_steps = {budget['max_steps']} iterations)")}[spent]
    if float(t[i]) < 0.5 * t_final and float(h[i]) < 1e-4 * t_final:
        cause = (f"its step size fell to {float(h[i]):.3g} s: the closed loop is stiff there, most likely a gain "
                 f"is too large{largest}, or the pose is pressed against a barrier")
    elif spent == "work":
        cause = (f"the batch is large for this law and horizon{largest}: split it, shorten t_final, or raise "
                 "max_work")
    else:
        cause = f"the horizon t_final = {t_final:g} s is long for this law at these settings{largest}"
    return (f"law {s.law.key}: the batch {what}, with {idx.size} pose(s) still running; the slowest, "
            f"q0s[{int(idx[i])}], reached t = {float(t[i]):.6g} s of {t_final:g} s: {cause}", float(t[i]))


def _sample(ttg: np.ndarray, where: np.ndarray, t_grid: np.ndarray, err_grid: np.ndarray, mask: np.ndarray,
            tg: np.ndarray, eg: np.ndarray, tol: float) -> None:
    """Take the next output sample (time tg, goal error eg) of the poses ``mask`` (global indices ``where``).

    Keeps ``ttg`` as :meth:`~pputils.SimulationResult.time_to_goal` defines it: the interpolated time of
    the last passage from >= tol to < tol, and nan while the error is >= tol.
    """
    e0 = err_grid[mask]
    t0 = t_grid[mask]
    above = eg >= tol
    entering = ~above & (e0 >= tol)
    new = np.where(above, np.nan, ttg[where])
    new[entering] = t0[entering] + (tg[entering] - t0[entering]) * (e0[entering] - tol) / (e0[entering] - eg[entering])
    ttg[where] = new
    err_grid[mask] = eg
    t_grid[mask] = tg


def _hermite(y0: np.ndarray, y1: np.ndarray, f0: np.ndarray, f1: np.ndarray, h, s) -> np.ndarray:
    """Cubic Hermite interpolant of a step at the fraction s in [0, 1]."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * f0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * f1)


# ----------------------------------------------------------------------------- API

def check_poses(value, name: str) -> np.ndarray:
    """A batch of poses as a new float array of shape (N, 3), N >= 1, all finite."""
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise ValueError(f"{name} must be an array of shape (N, 3) of finite real numbers, got {value!r}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting
        raise ValueError(f"{name} must be an array of shape (N, 3) of finite real numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] == 0:
        raise ValueError(f"{name} must have shape (N, 3) with N >= 1, got {arr.shape}")
    if not isinstance(value, np.ndarray) or arr.dtype.kind not in "iuf":
        # nested lists: numpy turns True into 1 and 1j into a complex array; name the first bad entry
        for i, row in enumerate(value if not isinstance(value, np.ndarray) else arr.tolist()):
            for j, v in enumerate(row):
                checks.real(v, f"{name}[{i}, {j}]")
    arr = arr.astype(float)
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise ValueError(f"{name}[{i}, {j}] = {arr[i, j]!r} must be a finite real number")
    return arr


def simulate_batch(law, q0s, t_final: float | None = None, goal=(0.0, 0.0, 0.0), reference: str | None = None, *,
                   dt: float = 0.01, stop_tol: float = 1e-3, tol: float = 0.01, rtol: float = RTOL,
                   atol: float = ATOL, on_violation: str = "return", max_steps: int = MAX_STEPS,
                   max_work: int = MAX_WORK, **params) -> BatchResult:
    """Simulate ``law`` from each pose of ``q0s`` (shape (N, 3)) and summarize each run.

    Parameters
    ----------
    law : str or Law
        Law key (``"3.16"``) or :class:`~pputils.registry.Law`.
    q0s : array_like, (N, 3)
        Initial poses (x0, y0, theta0) in the world frame.
    t_final, goal, reference, **params
        As for :func:`pputils.simulate`; the parameters are resolved per pose, so a default
        such as rho0_r = 2 r0 (Fig. 3.10) follows each pose.
    dt : float
        Output grid step (s), as in :func:`pputils.simulate`: the goal error is sampled at
        t = k dt (cubic Hermite interpolation inside each integration step) and
        ``time_to_goal`` interpolates linearly between samples, exactly as
        :meth:`~pputils.SimulationResult.time_to_goal` does on its grid.
    stop_tol : float
        A pose stops when it is at rest at the goal, as in :func:`pputils.simulate`:
        goal error < stop_tol and ``|v| + |omega| < stop_tol`` (DFL: position error and ``|v|``).
    tol : float
        Goal-error threshold of ``time_to_goal`` (the default of
        :meth:`~pputils.SimulationResult.time_to_goal`).
    rtol, atol : float
        Tolerances of the shared-step Dormand-Prince 5(4) integrator.
    on_violation : {"return", "raise"}
        A pose that crosses a bound stops with ``status "violated"`` (default: the batch
        result reports it), or the batch raises :class:`~pputils.BoundViolation` for the
        earliest crossing, with the :class:`BatchResult` in ``.result``.
    max_steps : int
        Largest number of iterations of the stepping loop, over the whole batch (default
        :data:`~pputils.verification.batch.MAX_STEPS`), before the batch is given up with a
        :class:`~pputils.SimulationError` naming the likely cause.
    max_work : int
        Work budget in pose-steps: trial steps summed over the running poses plus
        :data:`LOOP_WORK` per iteration, over the whole batch (default
        :data:`~pputils.verification.batch.MAX_WORK`, 1.85 times what the Monte Carlo study's chunk of 500
        poses of (2.19) uses). A batch of many thousands of poses may need a larger value, or
        splitting.

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        For ``q0s`` of the wrong shape, or naming the index of the first infeasible pose
        (``q0s[i] = ...: <reason>``), or a bad parameter, or t_final / dt over
        ``MAX_SAMPLES``.
    BoundViolation
        With ``on_violation="raise"``, for the earliest bound crossing.
    SimulationError
        A work budget was spent (or the run stalled), with the time the slowest pose reached;
        its ``result`` is the :class:`BatchResult` so far, where the poses still running (and
        any not started) have status ``"budget"``.
    """
    law = get_law(law)
    q0s, goal = check_poses(q0s, "q0s"), checks.pose(goal, "goal")
    t_final = checks.optional_positive(t_final, "t_final")
    dt, stop_tol, tol, rtol, atol = (checks.positive(v, n) for v, n in (
        (dt, "dt"), (stop_tol, "stop_tol"), (tol, "tol"), (rtol, "rtol"), (atol, "atol")))
    params = checks.params(params, f"(law {law.key})")
    if on_violation not in ("raise", "return"):
        raise ValueError(f"on_violation must be 'raise' or 'return', got {on_violation!r}")
    max_steps = checks.count(max_steps, "max_steps", "iterations of the stepping loop")
    max_work = checks.count(max_work, "max_work", "pose-steps")
    setups = _prepare_all(law, q0s, goal, reference, t_final, params)
    checks.sample_count(setups[0].t_final, dt, limit=MAX_SAMPLES, why="run time")
    t_end = setups[0].t_final
    N, n = q0s.shape[0], setups[0].y0.size
    names = list(law.bounds(0.0, setups[0].p)) if law.bounds is not None else []
    ttg, t_stop = np.full(N, np.nan), np.full(N, t_end)
    status = np.full(N, "t_final", dtype="<U8")
    final = np.empty((N, n))
    margin = {k: np.full(N, np.inf) for k in names}
    violated = {k: np.zeros(N, dtype=bool) for k in names}
    n_steps = 0
    budget = {"max_steps": int(max_steps), "max_work": int(max_work), "loops": 0, "work": 0}
    exhausted = None
    for idx in branch_groups(setups):
        if exhausted is not None:  # a group not started: its poses did not move
            status[idx], t_stop[idx], final[idx] = "budget", 0.0, np.stack([setups[i].y0 for i in idx])
            continue
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # non-finite stages are handled
            g = _run_group(merge([setups[i] for i in idx]), t_end, tol, stop_tol, rtol, atol, dt, budget)
        ttg[idx], t_stop[idx], status[idx], final[idx] = g["ttg"], g["t_stop"], g["status"], g["final"]
        for k in names:
            margin[k][idx], violated[k][idx] = g["margin"][k], g["violated"][k]
        n_steps += g["n_steps"]
        budget["loops"] += g["n_loops"]
        budget["work"] += g["n_work"]
        exhausted = g["exhausted"]
    probe = Setup(law, setups[0].reference, setups[0].p, setups[0].goal, setups[0].q0, final.T, t_end)
    final_error = _goal_error(probe, final.T)
    out = BatchResult(law=law.key, t_end=t_end, reached=final_error < stop_tol, time_to_goal=ttg,
                      min_margin=margin, violated=violated, final_error=final_error, final_state=final,
                      t_stop=t_stop, status=status, n_steps=n_steps, n_work=budget["work"])
    if exhausted is not None:
        raise SimulationError(exhausted[0], exhausted[1], out)
    if on_violation == "raise" and np.any(status == "violated"):
        bad = np.flatnonzero(status == "violated")
        i = int(bad[np.argmin(t_stop[bad])])
        name = next(k for k in names if violated[k][i])
        raise BoundViolation(f"law {law.key}: q0s[{i}] = {tuple(float(v) for v in q0s[i])}: {name} reached its bound "
                             f"at t = {t_stop[i]:.6g} s {law.equations.get('bound', '')}".rstrip(),
                             float(t_stop[i]), name, out)
    return out
