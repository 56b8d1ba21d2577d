"""Measurements that decide the thesis' claims (numpy only; no plotting).

Every function takes plain arrays (a time grid ``t`` and a signal sampled on it), so the
same measure applies to a :class:`~pputils.SimulationResult`, a turtlesim log or a
synthetic signal in a test. Windows are closed intervals ``[start, end]`` of time.

The book has one definition of "time to goal": :func:`settling_time` of the pose error
(distance + |heading error|) below 0.01, the instant after which the error stays below the
tolerance until the end of the run (``SimulationResult.time_to_goal``). The first instant
the error drops below a tolerance is a different measure, :func:`first_arrival`.
"""
from __future__ import annotations

import math

import numpy as np

from .. import simulation

__all__ = ["GOAL_TOL", "settling_time", "first_arrival", "window", "window_max", "tail_max", "time_inside",
           "fraction_inside", "peak_abs", "swing", "reversals", "crest_factor", "total_increase",
           "path_ratio", "vanish_time"]

#: pose-error tolerance of "time to goal" throughout the book
GOAL_TOL = 0.01


def _arrays(t, x) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape or t.size == 0:
        raise ValueError(f"t and x must be 1-d arrays of the same non-zero length, got {t.shape} and {x.shape}")
    return t, x


def settling_time(t, err, tol: float = GOAL_TOL) -> float | None:
    """Time after which ``err`` stays below ``tol`` to the end of the record (None if it ends above).

    The book's "time to goal" when ``err`` is the pose error: the one definition,
    :func:`pputils.simulation.settling_time` (linear interpolation between samples; 0.0 if the
    error is below ``tol`` throughout).
    """
    return simulation.settling_time(*_arrays(t, err), tol)


def first_arrival(t, err, tol: float = GOAL_TOL) -> float | None:
    """First time at which ``err`` drops below ``tol`` (None if never): :func:`pputils.simulation.first_arrival`."""
    return simulation.first_arrival(*_arrays(t, err), tol)


def window(t, x, start: float | None = None, end: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``x`` with ``start <= t <= end`` (either end open when None)."""
    t, x = _arrays(t, x)
    lo = -math.inf if start is None else start
    hi = math.inf if end is None else end
    keep = (t >= lo - 1e-12) & (t <= hi + 1e-12)
    if not keep.any():
        raise ValueError(f"the window [{start}, {end}] s contains no sample of a record on [{t[0]:g}, {t[-1]:g}] s")
    return t[keep], x[keep]


def window_max(t, x, start: float | None = None, end: float | None = None) -> float:
    """Largest |x| over the window [start, end]."""
    return float(np.max(np.abs(window(t, x, start, end)[1])))


def tail_max(t, x, last: float = 10.0) -> float:
    """Largest |x| over the last ``last`` seconds of the record (the book's residual of a slow run)."""
    t = np.asarray(t, dtype=float)
    return window_max(t, x, float(t[-1]) - last, None)


def tail_amplitude(t, x, last: float = 10.0) -> float:
    """Half the peak-to-peak of ``x`` over the last ``last`` seconds: how far a swing reaches either way."""
    t = np.asarray(t, dtype=float)
    return float(np.ptp(window(t, x, float(t[-1]) - last, None)[1])) / 2


def time_inside(t, x, band: float, start: float | None = None, end: float | None = None) -> float:
    """Total time within [start, end] during which |x| < band (sample-and-hold on the grid)."""
    tw, xw = window(t, x, start, end)
    if tw.size < 2:
        return 0.0
    inside = np.abs(xw[:-1]) < band
    return float(np.sum(np.diff(tw)[inside]))


def fraction_inside(t, x, band: float, start: float | None = None, end: float | None = None) -> float:
    """Share of the window [start, end] during which |x| < band."""
    tw, _ = window(t, x, start, end)
    span = float(tw[-1] - tw[0])
    return time_inside(t, x, band, start, end) / span if span > 0 else float(abs(_[0]) < band)


def peak_abs(t, x, start: float | None = None, end: float | None = None) -> float:
    """Alias of :func:`window_max`: the peak |x| over a window (e.g. the initial input peak)."""
    return window_max(t, x, start, end)


def swing(x) -> float:
    """Largest excursion of ``x`` to the side opposite to its initial sign (0 if none)."""
    x = np.asarray(x, dtype=float)
    return float(max(0.0, np.max(-np.sign(x[0]) * x)))


def reversals(x, eps: float = 1e-3) -> int:
    """Number of sign changes of ``x``, ignoring the samples with |x| <= eps (direction reversals of v)."""
    x = np.asarray(x, dtype=float)
    s = np.sign(x[np.abs(x) > eps])
    return int(np.count_nonzero(s[1:] != s[:-1])) if s.size else 0


def crest_factor(t, x, start: float | None = None, end: float | None = None) -> float:
    """Peak |x| divided by its root mean square over the window: 1 for a constant, large for a burst."""
    tw, xw = window(t, x, start, end)
    span = float(tw[-1] - tw[0])
    if span <= 0:
        raise ValueError("the window must span a positive time")
    rms = math.sqrt(float(np.trapezoid(xw ** 2, tw)) / span)
    return float(np.max(np.abs(xw))) / rms if rms > 0 else math.inf


def total_increase(x) -> float:
    """Sum of the positive steps of ``x`` between samples (0 for a non-increasing signal)."""
    d = np.diff(np.asarray(x, dtype=float))
    return float(d[d > 0].sum())


def path_ratio(x, y) -> float:
    """Path length divided by the straight-line distance from its first to its last point."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    length = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    chord = float(math.hypot(x[-1] - x[0], y[-1] - y[0]))
    if chord == 0:
        raise ValueError("the path ends where it starts: no straight-line distance to compare with")
    return length / chord


def vanish_time(t, v, w, tol: float = 0.05) -> float | None:
    """Time after which both inputs stay below ``tol`` in magnitude (None if they do not, to the end)."""
    t, v = _arrays(t, v)
    return settling_time(t, np.maximum(np.abs(v), np.abs(np.asarray(w, dtype=float))), tol)
