"""The argument checks of the public entry points, each rule in one place.

Every check raises a :class:`ValueError` that names the argument and the condition (and the
thesis equation where there is one). A *real number* is an int, a float, a numpy integer or
floating scalar (or a 0-d array of one), or another :class:`numbers.Real`; booleans, complex
values, strings and None are not. Non-finite values (nan, inf) are refused.

The elementwise functions of :mod:`pputils.kinematics` and :mod:`pputils.performance` do not
check: they follow numpy's rules (nan in, nan out).
Each takes the argument ``value``, its ``name`` for the message and, where there is one, the
thesis equation ``eq`` of the condition; the range checks take the resolved parameters ``p``.
"""
from __future__ import annotations

import math
import numbers
from typing import Any, Mapping

import numpy as np

#: most output samples t_final / dt + 1 of one run (a result holds ~20 arrays of that length, ~160 MB)
MAX_SAMPLES = 1_000_000
#: shortest horizon in s (below ~1e-300 s LSODA's steps become subnormal and it never ends)
MIN_T_FINAL = 1e-9


def is_real(value: Any) -> bool:
    """True for a real number as defined above (finite or not).

    Examples
    --------
    >>> is_real(1), is_real(1.5), is_real(True), is_real(1j), is_real("1")
    (True, True, False, False, False)
    """
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return isinstance(value, numbers.Real)


def _describe(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return " (a boolean is not a number)"
    if isinstance(value, (complex, np.complexfloating)) or (
            isinstance(value, np.ndarray) and value.dtype.kind == "c"):
        return " (a complex number is not accepted: its imaginary part would be dropped)"
    return f", got a {type(value).__name__}"


def article(value: Any) -> str:
    """"a float", "an int", "None": what ``value`` is, for a message."""
    if value is None:
        return "None"
    name = type(value).__name__
    return ("an " if name[:1] in "aeiouAEIOU" else "a ") + name


def real(value: Any, name: str, *, eq: str = "") -> float:
    """``float(value)``, or ``ValueError`` naming ``name`` unless it is a finite real number.

    Examples
    --------
    >>> real(True, "k1")
    Traceback (most recent call last):
        ...
    ValueError: k1 = True must be a finite real number (a boolean is not a number)
    """
    tail = f" {eq}" if eq else ""
    if not is_real(value):
        raise ValueError(f"{name} = {value!r} must be a finite real number{_describe(value)}{tail}")
    try:
        out = float(value)
    except OverflowError:  # an int beyond the float range
        raise ValueError(f"{name} = {value!r} is too large: it must be a finite real number{tail}") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} = {out!r} must be finite{tail}")
    return out


def positive(value: Any, name: str, *, eq: str = "") -> float:
    """:func:`real`, and > 0.

    Examples
    --------
    >>> positive(0, "dt")
    Traceback (most recent call last):
        ...
    ValueError: dt = 0.0 must be a positive finite number
    """
    out = real(value, name, eq=eq)
    if not out > 0:
        raise ValueError(f"{name} = {out!r} must be a positive finite number{' ' + eq if eq else ''}")
    return out


def optional_positive(value: Any, name: str, *, eq: str = "") -> float | None:
    """None (the default) stays None; anything else goes through :func:`positive`."""
    return None if value is None else positive(value, name, eq=eq)


def nonnegative(value: Any, name: str, *, eq: str = "") -> float:
    """:func:`real`, and >= 0."""
    out = real(value, name, eq=eq)
    if not out >= 0:
        raise ValueError(f"{name} = {out!r} must be a finite number >= 0{' ' + eq if eq else ''}")
    return out


def count(value: Any, name: str, what: str, *, zero: bool = False, cap: int | None = None) -> int:
    """A positive (``zero``: non-negative) integer counting ``what``, at most ``cap``; not a boolean or float.

    Examples
    --------
    >>> count(1.5, "n", "poses")
    Traceback (most recent call last):
        ...
    ValueError: n = 1.5 must be a positive integer (poses), got a float
    """
    kind = "non-negative" if zero else "positive"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} = {value!r} must be a {kind} integer ({what}), got a {type(value).__name__}")
    if not (value >= 0 if zero else value > 0):
        raise ValueError(f"{name} = {value!r} must be a {kind} integer ({what})")
    if cap is not None and value > cap:
        raise ValueError(f"{name} = {value!r} is over the limit of {cap:,} ({what})")
    return int(value)


def pose(value: Any, name: str) -> tuple[float, float, float]:
    """A pose (x, y, theta) as three finite floats."""
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise ValueError(f"{name} must be 3 finite numbers (x, y, theta), got {value!r}")
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{name} must be 3 finite numbers (x, y, theta), got {value!r}") from None
    if len(items) != 3:
        raise ValueError(f"{name} must be 3 finite numbers (x, y, theta), got {len(items)}: {value!r}")
    out = []
    for i, v in enumerate(items):
        if not is_real(v):
            raise ValueError(f"{name} must be 3 finite numbers (x, y, theta): {name}[{i}] = {v!r}{_describe(v)}")
        try:
            out.append(float(v))
        except OverflowError:
            out.append(math.inf)
        if not math.isfinite(out[-1]):
            raise ValueError(f"{name} must be 3 finite numbers (x, y, theta): {name}[{i}] = {v!r} is not finite")
    return tuple(out)  # type: ignore[return-value]


def params(values: Mapping[str, Any], where: str = "") -> dict[str, float]:
    """Every value of a parameter dict as a finite float, names strings; ``where`` ends the message."""
    tail = f" {where}" if where else ""
    if not isinstance(values, Mapping):
        raise ValueError(f"parameters must be a dict of names to numbers ({{'k1': 1.0}}), got {values!r:.80} "
                         f"({article(values)}){tail}")
    for name in values:
        if not isinstance(name, str):
            raise ValueError(f"parameter names must be strings, got {name!r} ({article(name)}){tail}")
    return {name: real(value, f"parameter {name}", eq=where) for name, value in values.items()}


def sample_count(t_final: float, dt: float, *, limit: int = MAX_SAMPLES, why: str = "memory") -> int:
    """``floor(t_final / dt) + 1`` output samples, at most ``limit`` (for the reason ``why``); t_final >= :data:`MIN_T_FINAL`.

    Examples
    --------
    >>> sample_count(6.0, 0.01)
    601
    >>> sample_count(1.0, 1e-12)
    Traceback (most recent call last):
        ...
    ValueError: dt = 1e-12 with t_final = 1 gives 1e+12 output samples; at most 1e+06 are allowed (memory): choose dt >= 1e-06
    """
    if not t_final >= MIN_T_FINAL:
        raise ValueError(f"t_final = {t_final:g} s is below {MIN_T_FINAL:g} s: so short a horizon makes the "
                         "integrator's steps subnormal and it never ends")
    n = t_final / dt
    if not n < limit:  # also catches n = inf (dt subnormal)
        raise ValueError(f"dt = {dt:g} with t_final = {t_final:g} gives {n + 1:.3g} output samples; "
                         f"at most {limit:.3g} are allowed ({why}): choose dt >= {t_final / (limit - 1):.3g}")
    return int(math.floor(n + 1e-9)) + 1



# ----------------------------------------------------------------------------- parameter ranges
# Called by the laws' registry entries on resolved parameters (floats), once per run.

def gains(p: Mapping, names, eq: str) -> None:
    """Each named parameter > 0."""
    for name in names:
        positive(p[name], name, eq=eq)


def unit_interval(value: float, name: str, eq: str, *, closed: bool = True) -> None:
    """0 < value <= 1 (``closed``) or 0 < value < 1."""
    if not (0 < value <= 1 if closed else 0 < value < 1):
        raise ValueError(f"{name} = {value!r} must be in (0, 1{']' if closed else ')'} {eq}")


def M(value: float, name: str = "M") -> None:  # noqa: N802 (the thesis' symbol)
    """0 < M <= 1: the condition of (2.2) under which T_b of (2.6) exists."""
    if not (math.isfinite(value) and 0 < value <= 1):
        raise ValueError(f"{name} = {float(value)!r} must satisfy 0 < {name} <= 1 (2.2); "
                         f"T_b of (2.6) is undefined at {name} = 0")


def performance(p: Mapping, suffix: str = "", eq: str = "(2.2)") -> None:
    """rho0 > rho_inf > 0 and l > 0 for the performance function named by ``suffix`` ("", "_r", "_g").

    Examples
    --------
    >>> performance({"rho0_r": 1.0, "rho_inf_r": 2.0, "l_r": 1.0}, "_r")
    Traceback (most recent call last):
        ...
    ValueError: rho0_r = 1 must be > rho_inf_r = 2: rho(t) must decrease (2.2)
    """
    names = (f"rho0{suffix}", f"rho_inf{suffix}", f"l{suffix}")
    rho0, rho_inf, l = (real(p[name], name, eq=eq) for name in names)
    if not rho_inf > 0:
        raise ValueError(f"{names[1]} = {rho_inf:g} must be > 0: rho(t) must stay strictly positive {eq}")
    if not rho0 > rho_inf:
        raise ValueError(f"{names[0]} = {rho0:g} must be > {names[1]} = {rho_inf:g}: rho(t) must decrease {eq}")
    if not l > 0:
        raise ValueError(f"{names[2]} = {l:g} must be > 0: the decay rate of rho(t) {eq}")


def xi0(p: Mapping) -> None:
    """The DFL integrator's start xi(0) != 0: omega = (u2 cos theta - u1 sin theta)/xi (section 2.3)."""
    if not (math.isfinite(p["xi0"]) and p["xi0"] != 0):
        raise ValueError(f"xi0 = {p['xi0']!r} must be finite and non-zero: the map from (u1, u2) "
                         "back to omega divides by xi = v (section 2.3)")


def reference(reference: str, p: Mapping) -> None:
    """The generator's parameters: k4, k5 > 0 (4.4); kd, kn2 > 0, kd < 2 sqrt(kn2), a moving start (4.8)-(4.9)."""
    if reference == "heating":
        gains(p, ("k4", "k5"), "(4.4)")
        return
    gains(p, ("kd", "kn2"), "(4.8)")
    if not p["kd"] < 2.0 * math.sqrt(p["kn2"]):
        raise ValueError(f"kd = {p['kd']:g} must be < 2 sqrt(kn2) = {2 * math.sqrt(p['kn2']):g}: "
                         "the damping condition stated with (4.8)")
    if p["xd0"] == 0 and p["vd0"] == 0:
        raise ValueError("xd0 = vd0 = 0 keeps the oscillator (4.9) at rest, so v_d = 0 for ever "
                         "and the reference never moves: give it a non-zero initial state")
