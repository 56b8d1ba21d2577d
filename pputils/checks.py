"""Argument checks shared by the public entry points (simulate, simulate_batch, turtlesim, the laws).

Every public function of pputils that takes a number calls one of these at its top, so
that a bad value is refused in one way: a :class:`ValueError` that names the argument and
says what it must be. A *real number* here is an ``int``, a ``float``, a numpy integer or
floating scalar (or a 0-d array of one), or any other :class:`numbers.Real`; booleans are
not numbers (``True`` is refused), nor are complex values (numpy's included), strings,
``None``, lists or dicts. Non-finite values (nan, inf) are refused too.

The elementwise functions of :mod:`pputils.kinematics`, :mod:`pputils.performance` and
:mod:`pputils.limits` do not call these: the simulator evaluates them thousands of
times per run, and on arrays they follow numpy's rules (nan in, nan out).

Examples
--------
>>> from pputils import checks
>>> checks.real(2, "k1")
2.0
>>> checks.real(True, "k1")
Traceback (most recent call last):
    ...
ValueError: k1 = True must be a finite real number (a boolean is not a number)
>>> checks.pose((0, 1, "x"), "q0")
Traceback (most recent call last):
    ...
ValueError: q0 must be 3 finite numbers (x, y, theta): q0[2] = 'x', got a str
"""
from __future__ import annotations

import math
import numbers
from typing import Any, Mapping

import numpy as np

__all__ = ["MAX_SAMPLES", "MIN_T_FINAL", "BATCH_MAX_SAMPLES", "EVENT_LOOP_MAX", "is_real", "real", "positive", "optional_positive", "pose", "poses", "params",
           "sample_count", "nonnegative", "event_loop", "options", "law_key", "count"]

#: largest number of output samples (t_final / dt + 1) that one run may produce; a
#: :class:`~pputils.SimulationResult` holds about 20 float arrays of that length, so
#: 1e6 samples are ~160 MB (the thesis figures need at most 30 001)
MAX_SAMPLES = 1_000_000
#: the shortest horizon in s (below ~1e-300 s the steps of LSODA become subnormal and it loops for ever)
MIN_T_FINAL = 1e-9
#: largest output grid of :func:`pputils.batch.simulate_batch` (it visits every grid point
#: of every pose in Python: 1e5 points of (4.23) take ~10 s on 2 loaded cores)
BATCH_MAX_SAMPLES = 100_000
#: largest number of simulator steps, and of controller ticks, of one turtlesim run
#: (2e5 ticks of (3.5) take ~5 s on 2 loaded cores)
EVENT_LOOP_MAX = 200_000


def is_real(value: Any) -> bool:
    """True for a real number as defined in the module docstring (finite or not).

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        Whether ``value`` is an int, float, numpy real scalar or other :class:`numbers.Real`,
        and not a boolean.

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


def _a(value: Any) -> str:
    name = type(value).__name__
    return ("an " if name[:1] in "aeiouAEIOU" else "a ") + name


def real(value: Any, name: str, *, eq: str = "") -> float:
    """``value`` as a float, or ``ValueError`` naming ``name`` unless it is a finite real number.

    Parameters
    ----------
    value : object
        The argument to check.
    name : str
        Its name, used in the message.
    eq : str, optional
        Thesis equation to cite in the message (``"(2.2)"``).

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    ValueError
        If ``value`` is not a real number (see the module docstring) or is not finite.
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
    """:func:`real`, and also ``ValueError`` unless the value is > 0.

    Parameters
    ----------
    value : object
        The argument to check.
    name : str
        Its name, used in the message.
    eq : str, optional
        Thesis equation to cite in the message.

    Returns
    -------
    float
        ``float(value)``, which is > 0.

    Raises
    ------
    ValueError
        If ``value`` is not a finite real number > 0.

    Examples
    --------
    >>> positive(0.01, "dt")
    0.01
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
    """None stays None (meaning "the default"); anything else goes through :func:`positive`.

    Parameters
    ----------
    value : object
        The argument to check, or None.
    name : str
        Its name, used in the message.
    eq : str, optional
        Thesis equation to cite in the message.

    Returns
    -------
    float or None
        ``float(value)`` (> 0) or None.
    """
    return None if value is None else positive(value, name, eq=eq)


def pose(value: Any, name: str) -> tuple[float, float, float]:
    """A pose (x, y, theta) as three floats, or ``ValueError`` naming ``name`` and the component.

    Parameters
    ----------
    value : sequence of 3 real numbers
        The pose (m, m, rad).
    name : str
        Its name (``"q0"``, ``"goal"``).

    Returns
    -------
    tuple of 3 float
        The pose.

    Raises
    ------
    ValueError
        If ``value`` is not a sequence of exactly three finite real numbers.
    """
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


def poses(value: Any, name: str) -> np.ndarray:
    """A batch of poses as a float array of shape (N, 3), N >= 1, or ``ValueError``.

    Parameters
    ----------
    value : array_like, shape (N, 3)
        Real numbers only (no complex, boolean, string or object entries), all finite.
    name : str
        Its name (``"q0s"``).

    Returns
    -------
    ndarray, shape (N, 3)
        A new float array.

    Raises
    ------
    ValueError
        For a wrong shape, a non-real entry or a non-finite entry (the first one is named).
    """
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
        rows = value if not isinstance(value, np.ndarray) else arr.tolist()
        for i, row in enumerate(rows):
            for j, v in enumerate(row):
                real(v, f"{name}[{i}, {j}]")
    arr = arr.astype(float)
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise ValueError(f"{name}[{i}, {j}] = {arr[i, j]!r} must be a finite real number")
    return arr


def params(values: Mapping[str, Any], where: str = "") -> dict[str, float]:
    """Every value of a parameter dict as a finite float, or ``ValueError`` naming the parameter.

    Parameters
    ----------
    values : mapping of str to real number
        Law parameters as the user passed them (``k1=...``).
    where : str, optional
        Appended to the message (``"(law 3.16)"``).

    Returns
    -------
    dict of str to float
        The same parameters as floats.

    Raises
    ------
    ValueError
        If ``values`` is not a mapping, a name is not a string, or a value is not a finite
        real number.
    """
    tail = f" {where}" if where else ""
    if not isinstance(values, Mapping):
        raise ValueError(f"parameters must be a dict of names to numbers ({{'k1': 1.0}}), got {values!r:.80} "
                         f"({_a(values)}){tail}")
    for name in values:
        if not isinstance(name, str):
            raise ValueError(f"parameter names must be strings, got {name!r} ({_a(name)}){tail}")
    return {name: real(value, f"parameter {name}", eq=where) for name, value in values.items()}


def sample_count(t_final: float, dt: float, *, limit: int = MAX_SAMPLES, why: str = "memory") -> int:
    """Number of output samples t = 0, dt, ..., t_final; ``ValueError`` stating the limit when above ``limit``.

    Parameters
    ----------
    t_final : float
        Horizon (s), > 0.
    dt : float
        Output step (s), > 0.
    limit : int
        Largest allowed number of samples (default :data:`MAX_SAMPLES`).
    why : str
        The reason for the limit, quoted in the message.

    Returns
    -------
    int
        ``floor(t_final / dt) + 1``.

    Raises
    ------
    ValueError
        If the grid has more than ``limit`` samples (the output would not fit in memory,
        or take minutes to fill), or ``t_final`` < :data:`MIN_T_FINAL`.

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


def nonnegative(value: Any, name: str, *, eq: str = "") -> float:
    """:func:`real`, and also ``ValueError`` unless the value is >= 0.

    Parameters
    ----------
    value : object
        The argument to check.
    name : str
        Its name, used in the message.
    eq : str, optional
        Thesis equation to cite in the message.

    Returns
    -------
    float
        ``float(value)``, which is >= 0.
    """
    out = real(value, name, eq=eq)
    if not out >= 0:
        raise ValueError(f"{name} = {out!r} must be a finite number >= 0{' ' + eq if eq else ''}")
    return out


def event_loop(rate: float, dt: float, t_final: float, *, limit: int = EVENT_LOOP_MAX) -> None:
    """Refuse a turtlesim timing that its integer-microsecond event loop cannot run.

    Parameters
    ----------
    rate : float
        Controller rate (Hz), > 0.
    dt : float
        Simulator step (s), > 0.
    t_final : float
        Horizon (s), > 0.
    limit : int
        Largest number of simulator steps, and of controller ticks, of one run.

    Raises
    ------
    ValueError
        If the step or the controller period rounds to 0 microseconds (the loop would not
        advance), or the run would take more than ``limit`` steps or ticks.

    Examples
    --------
    >>> event_loop(62.5, 0.016, 10.0)
    >>> event_loop(3e6, 0.016, 10.0)
    Traceback (most recent call last):
        ...
    ValueError: rate = 3e+06 Hz gives a controller period of 0.333 us, which rounds to 0 on the replica's 1 us clock: the rate must be < 2e+06 Hz
    """
    if not (t_final * 1e6 < 2.0 ** 62 and dt <= t_final):
        raise ValueError(f"t_final = {t_final:g} s and dt = {dt:g} s: the horizon must hold at least one "
                         "simulator step and fit the replica's integer microsecond clock")
    if not round(dt * 1e6) >= 1:  # round half to even: 0.5 us rounds to 0
        raise ValueError(f"dt = {dt:g} s rounds to 0 on the replica's 1 us clock: it must be > 5e-07 s")
    if not 1e6 / rate < 2.0 ** 62:
        raise ValueError(f"rate = {rate:g} Hz gives a controller period that does not fit the replica's "
                         "integer microsecond clock: the rate must be >= 1e-12 Hz")
    if not round(1e6 / rate) >= 1:
        raise ValueError(f"rate = {rate:g} Hz gives a controller period of {1e6 / rate:.3g} us, which rounds to 0 "
                         f"on the replica's 1 us clock: the rate must be < 2e+06 Hz")
    steps = t_final / (round(dt * 1e6) / 1e6)
    if not steps <= limit:
        raise ValueError(f"t_final = {t_final:g} s with dt = {dt:g} s is {steps:.3g} simulator steps; "
                         f"at most {limit:.3g} are allowed: shorten t_final or lengthen dt")
    ticks = t_final * 1e6 / round(1e6 / rate)
    if not ticks <= limit:
        raise ValueError(f"t_final = {t_final:g} s at rate = {rate:g} Hz is {ticks:.3g} controller ticks; "
                         f"at most {limit:.3g} are allowed: shorten t_final or lower the rate")


#: keyword arguments of :func:`pputils.simulate` that are not numbers
_NON_NUMERIC = {"reference": None, "method": None, "goal": "pose"}


def options(values: Mapping[str, Any]) -> dict[str, Any]:
    """Check the keyword arguments a figure's run helper passes on to :func:`pputils.simulate`.

    Parameters
    ----------
    values : mapping
        Law parameters and simulation options (``k1``, ``dt``, ``t_final``, ``goal``, ...).

    Returns
    -------
    dict
        The same options: numbers as floats, ``goal`` as a pose tuple, ``reference`` and
        ``method`` unchanged (:func:`pputils.simulate` checks them), None left as None.

    Raises
    ------
    ValueError
        If a numeric option is not a finite real number, or ``goal`` is not a pose.
    """
    out: dict[str, Any] = {}
    for name, value in values.items():
        kind = _NON_NUMERIC.get(name, "number")
        if value is None or kind is None:
            if isinstance(value, (list, dict, set)):
                raise ValueError(f"{name} = {value!r} must be a string or None")
            out[name] = value
        elif kind == "pose":
            out[name] = pose(value, name)
        else:
            out[name] = real(value, name)
    return out


def law_key(value: Any) -> str:
    """A law key must be a string: ``4.20`` (a float) would silently become ``"4.2"``.

    Parameters
    ----------
    value : object
        The key.

    Returns
    -------
    str
        ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not a string.
    """
    if not isinstance(value, str):
        raise ValueError(f"a law key must be a string such as '4.20', got {value!r} ({type(value).__name__})")
    return value


def count(value: Any, name: str, what: str, *, zero: bool = False, cap: int | None = None) -> int:
    """``value`` as an int, or ``ValueError`` naming ``name`` unless it is a positive (or, with
    ``zero``, non-negative) integer, at most ``cap``; booleans and floats are not counts.

    Parameters
    ----------
    value : object
        The argument to check.
    name : str
        Its name, used in the message.
    what : str
        What it counts, used in the message (``"pose-steps"``).
    zero : bool
        Accept 0 (a seed, say).
    cap : int, optional
        Largest value accepted.

    Returns
    -------
    int
        ``int(value)``.

    Raises
    ------
    ValueError
        If ``value`` is not an integer in range.

    Examples
    --------
    >>> count(3, "n", "poses")
    3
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
