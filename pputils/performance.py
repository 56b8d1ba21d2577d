"""Prescribed-performance functions, error transformations (thesis section 2.2) and 0/0 limits.

Parameters
----------
t : float or ndarray
    Time (s).
rho0, rho_inf, l : float
    The performance function rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf (2.2), rho0 > rho_inf > 0, l > 0.
e, ehat, e0 : float or ndarray
    An error, the modulated error e/rho (2.3), the error at t = 0.
rho_t, rho : float or ndarray
    The value rho(t) > 0 of a performance function.
M : float
    The bound on the side opposite to e(0) is -M rho(t) (or M rho(t)), 0 < M <= 1 (2.2).
positive : bool
    The branch of (2.6): True for e(0) >= 0, False for e(0) <= 0.
x : float or ndarray
    The argument (rad) of a ratio that is 0/0 at x = 0.

Every function is elementwise: floats take a scalar path through :mod:`math` (the simulator
calls them thousands of times per run), arrays go through numpy, with the same values to
within rounding. They do not check their arguments: the laws' entries check parameter ranges
once, before a run (:mod:`pputils.checks`).
"""
from __future__ import annotations

import math

import numpy as np

ArrayLike = float | np.ndarray

__all__ = ["rho", "rho_dot", "rho_ddot", "alpha", "alpha_dot", "bounds", "T_a", "T_b", "dT", "jacobian", "eps_over_e",
           "E_limit", "sin_over", "sincos_over", "sin2_over", "sin_ratio"]


def _exp(x: ArrayLike) -> ArrayLike:
    return math.exp(x) if isinstance(x, float) else np.exp(x)


def _log1p(x: ArrayLike) -> ArrayLike:
    if isinstance(x, float):
        return math.log1p(x) if x > -1.0 else (-math.inf if x == -1.0 else math.nan)
    return np.log1p(x)


def rho(t: ArrayLike, rho0: float, rho_inf: float, l: float) -> ArrayLike:
    """Performance function rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf (2.2), (3.11).

    Examples
    --------
    >>> rho(0.0, 2.0, 0.1, 1.0), round(rho(50.0, 2.0, 0.1, 1.0), 12)
    (2.0, 0.1)
    """
    return (rho0 - rho_inf) * _exp(-l * t) + rho_inf


def rho_dot(t: ArrayLike, rho0: float, rho_inf: float, l: float) -> ArrayLike:
    """rho'(t) < 0."""
    return -l * (rho0 - rho_inf) * _exp(-l * t)


def rho_ddot(t: ArrayLike, rho0: float, rho_inf: float, l: float) -> ArrayLike:
    """rho''(t) > 0."""
    return l * l * (rho0 - rho_inf) * _exp(-l * t)


def alpha(t: ArrayLike, rho0: float, rho_inf: float, l: float) -> ArrayLike:
    """alpha(t) = -rho'(t)/rho(t) > 0, tending to 0 (below (2.5))."""
    return -rho_dot(t, rho0, rho_inf, l) / rho(t, rho0, rho_inf, l)


def alpha_dot(t: ArrayLike, rho0: float, rho_inf: float, l: float) -> ArrayLike:
    """alpha'(t) = -rho''/rho + alpha^2 (needed by the DFL law (2.19))."""
    r = rho(t, rho0, rho_inf, l)
    a = -rho_dot(t, rho0, rho_inf, l) / r
    return -rho_ddot(t, rho0, rho_inf, l) / r + a * a


def bounds(t: ArrayLike, rho0: float, rho_inf: float, l: float, M: float, e0: float) -> tuple[ArrayLike, ArrayLike]:
    """(lower, upper) bound of (2.2): (-M rho, rho) for e(0) >= 0, (-rho, M rho) for e(0) < 0.

    The thesis lists e(0) = 0 under both cases; here it takes the first.
    """
    r = rho(t, rho0, rho_inf, l)
    if e0 >= 0:
        return -M * r, r
    return -r, M * r


def T_a(ehat: ArrayLike, M: float, positive: bool = True) -> ArrayLike:
    """Transformation T_a of (2.6), on ehat in (-M, 1) (``positive``) or (-1, M).

    T_a(0) = ln M, so eps/e is unbounded at e = 0 (section 2.2): the laws use T_b.
    """
    if positive:
        return np.log((M + ehat) / (1.0 - ehat))
    return np.log((1.0 + ehat) / (M - ehat))


def T_b(ehat: ArrayLike, M: float, positive: bool = True) -> ArrayLike:
    """Transformation T_b of (2.6), T_b(0) = 0, written with ``log1p`` to stay accurate near 0.

    Examples
    --------
    >>> T_b(0.0, 0.5)
    0.0
    """
    if positive:
        return _log1p(ehat / M) - _log1p(-ehat)
    return _log1p(ehat) - _log1p(-ehat / M)


def dT(ehat: ArrayLike, M: float, positive: bool = True) -> ArrayLike:
    """dT/dehat, the same for T_a and T_b (they differ by the constant ln M)."""
    if positive:
        return 1.0 / (M + ehat) + 1.0 / (1.0 - ehat)
    return 1.0 / (1.0 + ehat) + 1.0 / (M - ehat)


def jacobian(ehat: ArrayLike, rho_t: ArrayLike, M: float, positive: bool = True) -> ArrayLike:
    """J_T = (dT/dehat) / rho of (2.5), strictly positive on the performance domain."""
    return dT(ehat, M, positive) / rho_t


# ----------------------------------------------------------------------------- 0/0 ratios
# Each ratio below is 0/0 at a singular point of a law and is evaluated through its limit:
# arrays with numpy.sinc (exactly 1 at 0), floats with a series below 1e-8 (exact in doubles).

def _log1p_over(x: ArrayLike) -> ArrayLike:
    """log1p(x)/x, with 1 - x/2 + x^2/3 for |x| < 1e-6."""
    if isinstance(x, float):
        return 1.0 - x / 2.0 + x * x / 3.0 if abs(x) < 1e-6 else _log1p(x) / x
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-6
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x / 2.0 + x * x / 3.0, np.log1p(safe) / safe)


def eps_over_e(e: ArrayLike, rho_t: ArrayLike, M: float, positive: bool = True) -> ArrayLike:
    """eps/e = T_b(e/rho)/e, with its limit E = (1 + M)/(rho M) at e = 0 (section 2.2).

    Examples
    --------
    >>> bool(abs(eps_over_e(0.0, 1.0, 0.5) - E_limit(1.0, 0.5)) < 1e-12)
    True
    """
    ehat = e / rho_t if isinstance(e, float) and isinstance(rho_t, float) else np.asarray(e, dtype=float) / rho_t
    if positive:
        ratio = _log1p_over(ehat / M) / M + _log1p_over(-ehat)
    else:
        ratio = _log1p_over(ehat) + _log1p_over(-ehat / M) / M
    return ratio / rho_t


def E_limit(rho_t: ArrayLike, M: float) -> ArrayLike:
    """E = (1 + M)/(rho M): eps/e at e = 0 for T_b (section 2.2)."""
    return (1.0 + M) / (rho_t * M)


def _sinx_x(x: float) -> float:
    return math.sin(x) / x if abs(x) > 1e-8 else 1.0 - x * x / 6.0


def sin_over(x: ArrayLike) -> ArrayLike:
    """sin(x)/x, 1 at x = 0 (used by (4.2)).

    Examples
    --------
    >>> sin_over(0.0), round(sin_over(0.5), 12)
    (1.0, 0.958851077208)
    """
    if isinstance(x, float):
        return _sinx_x(x)
    return np.sinc(np.asarray(x) / np.pi)


def sincos_over(x: ArrayLike) -> ArrayLike:
    """sin(x) cos(x)/x = sin(2x)/(2x), 1 at x = 0 (used by (3.3), (3.5))."""
    if isinstance(x, float):
        return _sinx_x(2.0 * x)
    return np.sinc(2.0 * np.asarray(x) / np.pi)


def sin2_over(x: ArrayLike) -> ArrayLike:
    """sin(x)^2/x, 0 at x = 0 (used by (3.5))."""
    if isinstance(x, float):
        return math.sin(x) * _sinx_x(x)
    x = np.asarray(x)
    return np.sin(x) * np.sinc(x / np.pi)


def sin_ratio(x: ArrayLike, rho: ArrayLike) -> ArrayLike:
    """sin(x)/sin(x/rho), rho at x = 0 (C.4, D.2); valid while ``|x/rho| < pi``, nan for rho = 0.

    Examples
    --------
    >>> sin_ratio(0.0, 0.5)
    0.5
    """
    if isinstance(x, float) and isinstance(rho, float):
        try:
            return rho * _sinx_x(x) / _sinx_x(x / rho)
        except ZeroDivisionError:
            return math.nan
    x = np.asarray(x)
    return rho * np.sinc(x / np.pi) / np.sinc(x / (rho * np.pi))
