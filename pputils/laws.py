"""Every control law of the thesis, keyed by its equation number.

A law is a small :class:`Law` record around plain functions. There are three families,
and each family's functions take the coordinates that the thesis writes the law in:

``"polar"`` (chapter 3)
    ``control(t, r, gamma, delta, p) -> (v, omega)``; V and the claimed V' take the same arguments.
``"tv"`` (time-varying, chapter 4)
    ``control(t, e1, e2, e3, vd, p) -> (u1, u2)``, applied as v = v_d cos e3 - u1,
    omega = omega_d - u2 (4.1); V takes ``(t, e1, e2, e3, p)`` and the claim also ``vd``.
``"dfl"`` (dynamic feedback linearization, section 2.3)
    ``control(t, ex, ey, dex, dey, p) -> (u1, u2)`` = (x'', y''); the simulator adds the
    integrator xi on v and maps (u1, u2) back to (v, omega).

``p`` is a plain dict of floats. All functions are numpy-elementwise, so they accept
arrays (a batch of poses) as well as floats.

Where a law as printed does not give the V' the thesis claims, the printed law stays
under its key and the corrected one is added under the key with a ``c`` suffix.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from . import checks as _args  # argument checks; `checks` is a Law field and a custom_law argument
from . import performance as pf
from .limits import sin2_over, sin_over, sin_ratio, sincos_over

HALF_PI = 0.5 * np.pi

__all__ = ["Law", "LAWS", "get_law", "custom_law", "Params", "ParamInfo", "FromStart", "cases", "polar_laws",
           "bounded_cases", "turtlesim_laws", "missing_companions",
           "parameter_table"]


class Params(dict):
    """The parameters ``p`` a law's functions receive: a dict whose missing key is a clear error.

    ``p["k9"]`` for a name the law does not have raises ``ValueError`` naming it and the
    law's known parameters (a plain dict would raise a bare ``KeyError``).

    Parameters
    ----------
    values : mapping or iterable of (str, float) pairs, optional
        The parameters by name, as ``dict(values)`` takes them; empty by default.
    law : str, optional
        The law's key (``"3.16"``), named in the error message; ``"?"`` by default.
    hint : str, optional
        Text appended to the error message (e.g. how to set the parameter); empty by default.
    """

    def __init__(self, values=(), law: str = "?", hint: str = ""):
        super().__init__(values)
        self.law = law
        self.hint = hint

    def __missing__(self, name):
        known = ", ".join(k for k in self if k not in ("sx", "sy")) or "none"
        raise _UnsetParameter(f"law {self.law}: parameter {name!r} is not set; the law's parameters are: {known}"
                         f"{self.hint}")


class FromStart:
    """A parameter default that depends on the initial pose (e.g. rho0_r = 2 r(0)).

    ``FromStart(fn, text)(c0)`` is ``fn(c0)``, where ``c0`` holds the initial coordinates in
    the goal frame (``r``, ``gamma``, ``delta``, ``xg``, ``yg``, ``thg``, ...); ``text`` says
    what it is, in the messages and in ``Law.parameters``.

    Parameters
    ----------
    fn : callable
        ``fn(c0) -> float``: the default value, computed from the dict ``c0`` of initial
        coordinates in the goal frame (lengths in m, angles in rad).
    text : str
        How the default reads for a person (``"2 r(0)"``); it is also the ``repr`` of the object.
    """

    def __init__(self, fn: Callable, text: str):
        self.fn, self.text = fn, text

    def __call__(self, c0):
        return self.fn(c0)

    def __repr__(self) -> str:
        return self.text


@dataclass(frozen=True)
class ParamInfo:
    """One parameter of a law (:meth:`Law.parameters`): its value for a start, default and meaning."""

    name: str
    value: float
    default: str
    meaning: str
    equation: str
    from_start: bool = False

    def __str__(self) -> str:
        dep = f"  [default {self.default}]" if self.from_start else ""
        return f"{self.name} = {self.value:.7g}: {self.meaning} {self.equation}{dep}"


@dataclass(frozen=True)
class Law:
    """A control law and what the thesis claims about it.

    Attributes
    ----------
    key : str
        Registry key: the thesis' equation number (``"3.16"``), ``c`` suffix for a correction.
    title : str
        One line saying what the law does.
    family : {"polar", "tv", "dfl"}
        Which coordinates the functions take (see the module docstring).
    control, lyapunov, vdot_claim : callable
        The law, its Lyapunov function and the derivative the thesis claims for it.
    bounds : callable or None
        ``bounds(t, p) -> {coordinate: (lower, upper)}``: the performance bounds it guarantees.
    equations : dict
        Thesis equation numbers of the law, its Lyapunov function, its claim and its bound.
    defaults : mapping
        Default parameters per reference (``"none"``, ``"heating"``, ``"oscillator"``);
        a value may be a callable of the initial coordinates (e.g. rho0_r = 2 r0).
    t_final : mapping
        Default simulated time per reference.
    checks : callable
        ``checks(p)`` raises ``ValueError`` for a parameter outside its range.
    claim_holds : bool
        Whether the law as written gives exactly the claimed V' (checked by the tests).
    note : str
        What we found, and for a ``c`` law what was changed and why.
    regulates_heading : bool
        False for the DFL laws, which steer the position only (their goal error leaves the heading out).
    references : tuple of str
        The reference generators the law runs with (``("none",)`` for the laws of chapters 2-3).
    integrator : mapping
        Per reference, ``(method, rtol, measured error)``: the integrator :func:`pputils.simulate`
        uses by default, chosen by measurement (``python -m bench.run``); atol = rtol / 100.
    gain_ranges : mapping
        Per reference, the Monte Carlo boxes of the free parameters, ``name -> (low, high, "log" | "lin")``
        (``pputils.verification.montecarlo``); required for a law with bounds.
    turtlesim_t_final : float or None
        Simulated time of the law's chapter-5 turtlesim figures; None if chapter 5 does not run it.
    """

    key: str
    title: str
    family: str
    control: Callable
    lyapunov: Callable
    vdot_claim: Callable
    equations: Mapping[str, str]
    defaults: Mapping[str, Mapping[str, float | Callable]]
    t_final: Mapping[str, float]
    bounds: Callable | None = None
    checks: Callable | None = None
    claim_holds: bool = True
    note: str = ""
    regulates_heading: bool = True
    references: tuple[str, ...] = field(default=("none",))
    integrator: Mapping[str, tuple[str, float, float]] = field(default_factory=dict)
    gain_ranges: Mapping[str, Mapping[str, tuple]] = field(default_factory=dict)
    turtlesim_t_final: float | None = None

    def __repr__(self) -> str:  # keep notebook output short and stable
        return f"Law({self.key!r}: {self.title})"

    def __post_init__(self):
        # a function written outside pputils may take floats only: make it take arrays too
        for name in ("control", "lyapunov", "vdot_claim", "bounds"):
            fn = getattr(self, name)
            if fn is not None and not _is_ours(fn):
                object.__setattr__(self, name, (_pointwise_bounds if name == "bounds" else _pointwise)(fn))

    def parameters(self, q0=(-1.0, -1.0, 0.0), reference: str | None = None,
                   goal=(0.0, 0.0, 0.0)) -> list[ParamInfo]:
        """Each parameter with its default resolved for the start ``q0``, its meaning and equation.

        ``reference`` picks the defaults of a chapter-4 law (``"heating"`` by default).

        Parameters
        ----------
        q0 : (x, y, theta), optional
            Initial pose in the world frame (m, m, rad) for which the defaults that depend on
            the start (:class:`FromStart`, e.g. rho0_r = 2 r(0)) are resolved; default (-1, -1, 0).
        reference : {"heating", "oscillator"}, optional
            Desired-velocity generator of a chapter-4 law ((4.4) or (4.8)-(4.9)); default the
            law's first (heating). The other laws take none: passing one raises ``ValueError``.
        goal : (x_d, y_d, theta_d), optional
            Goal pose in the world frame (m, m, rad); the start is expressed in its frame.
            Default the origin (0, 0, 0).

        Returns
        -------
        list of ParamInfo
            One entry per default parameter of the law for that reference, in the order of
            :attr:`defaults`: name, resolved value, default (a number or the :class:`FromStart`
            text), meaning and thesis equation.

        Examples
        --------
        >>> [str(p) for p in LAWS["3.16"].parameters((-1, -1, 0)) if p.name == "rho0_r"]
        ['rho0_r = 2.828427: initial value rho(0) of the performance function (bound on r) (2.2)  [default 2 r(0)]']
        """
        from .simulation import _context, _floats  # noqa: PLC0415 (simulation imports this module)

        ref = self._reference(reference)
        c0 = _context(_floats("q0", q0, 3), _floats("goal", goal, 3))
        out = []
        for name, default in self.defaults[ref].items():
            value = default(c0) if callable(default) else default
            meaning, eq = _meaning(self, name, ref)
            out.append(ParamInfo(name, float(value), repr(default) if callable(default) else f"{float(default):g}",
                                 meaning, eq, callable(default)))
        return out

    def parameter_table(self, q0=(-1.0, -1.0, 0.0), reference: str | None = None, goal=(0.0, 0.0, 0.0)) -> str:
        """:meth:`parameters` as text, one line each (what ``python -m pputils params`` prints).

        Parameters
        ----------
        q0 : (x, y, theta), optional
            Initial pose in the world frame (m, m, rad) the defaults are resolved for, also
            printed in the heading line; default (-1, -1, 0).
        reference : {"heating", "oscillator"}, optional
            Generator of a chapter-4 law (default heating); None for the other laws.
        goal : (x_d, y_d, theta_d), optional
            Goal pose in the world frame (m, m, rad); default (0, 0, 0).

        Returns
        -------
        str
            A heading line (law, reference, q0), then one indented line per parameter.
        """
        ref = self._reference(reference)
        q = ", ".join(f"{float(v):g}" for v in q0)
        head = f"law {self.key}{' with ' + ref if ref != 'none' else ''}: parameters for q0 = ({q})"
        return "\n".join([head, *(f"  {p}" for p in self.parameters(q0, reference, goal))])

    def bounded_coordinates(self) -> tuple[str, ...]:
        """The coordinates the law keeps inside bounds (``("r", "gamma")`` for 3.16)."""
        if self.bounds is None:
            return ()
        from .simulation import prepare  # noqa: PLC0415

        try:
            setup = prepare(self, (-1.0, -1.0, 0.0), reference=self.references[0] if self.family == "tv" else None)
        except ValueError:
            return ()
        return tuple(self.bounds(0.0, setup.p))

    def _reference(self, reference: str | None) -> str:
        if self.family != "tv":
            if reference not in (None, "none"):
                raise ValueError(f"law {self.key} takes no reference generator (only the chapter-4 laws do)")
            return "none"
        ref = reference or self.references[0]
        if ref not in self.defaults:
            raise ValueError(f"law {self.key}: reference must be one of {', '.join(self.defaults)}, got {ref!r}")
        return ref

    def describe(self) -> str:
        """What ``help(law)`` shows: the law's title, equations, functions, parameters and notes."""
        sig = {"polar": "control(t, r, gamma, delta, p) -> (v, omega)",
               "tv": "control(t, e1, e2, e3, vd, p) -> (u1, u2), applied as v = vd cos e3 - u1, omega = -u2 (4.1)",
               "dfl": "control(t, ex, ey, dex, dey, p) -> (u1, u2) = (x'', y'') (section 2.3)"}.get(self.family, "")
        eqs = ", ".join(f"{k} {v}" for k, v in self.equations.items())
        lines = [f"Law {self.key}: {self.title}", "",
                 f"family {self.family!r}: {sig}", f"equations: {eqs}",
                 f"bounded coordinates: {', '.join(self.bounded_coordinates()) or 'none'}",
                 f"references: {', '.join(self.references)}"]
        if not self.claim_holds:
            lines.append("the claimed V' does not hold for the law as printed (see note)")
        if self.note:
            lines.append(f"note: {self.note}")
        for ref in self.defaults:
            try:
                table = self.parameter_table(reference=None if ref == "none" else ref)
            except ValueError as exc:
                table = f"parameters: {exc}"
            lines += ["", table]
        lines += ["", "Simulate with pputils.simulate(law, q0, **parameters); "
                  "law.parameters(q0) gives the defaults for another start."]
        doc = getattr(self.control, "__doc__", None)
        if doc:
            import inspect  # noqa: PLC0415
            lines += ["", "The control function:", "", *("    " + ln for ln in inspect.cleandoc(doc).splitlines())]
        return "\n".join(lines)


class _LawDoc:
    """``Law.__doc__`` is the class docstring; ``law.__doc__`` is that law's own description."""

    def __init__(self, doc: str):
        self.doc = doc

    def __get__(self, obj, cls=None):
        return self.doc if obj is None else obj.describe()


Law.__doc__ = _LawDoc(Law.__doc__)


def _is_ours(fn) -> bool:
    return getattr(fn, "_pointwise", False) or str(getattr(fn, "__module__", "") or "").startswith("pputils.")


def _shape(*values) -> tuple:
    return np.broadcast_shapes(*(np.shape(v) for v in values if isinstance(v, np.ndarray) and v.ndim > 0))


def _at(value, idx, shape):
    return np.broadcast_to(value, shape)[idx].item() if isinstance(value, np.ndarray) and value.ndim > 0 else value


def _point_params(p, idx, shape):
    q = {k: _at(v, idx, shape) for k, v in p.items()}
    return Params(q, p.law, p.hint) if isinstance(p, Params) else q


def _fits(out, shape) -> bool:
    try:
        for o in (out if isinstance(out, tuple) else (out,)):
            np.broadcast_to(np.asarray(o, dtype=float), shape)
        return True
    except (TypeError, ValueError):
        return False


def _pointwise(fn: Callable) -> Callable:
    """``fn(t, *coords, p)`` that also takes arrays: if ``fn`` fails on them (``math.cos``,
    ``if gamma > 0:``), it is called once per point and the results are stacked."""
    state = {"arrays": True}

    def wrapper(t, *args):
        *coords, p = args
        shape = _shape(t, *coords, *p.values())
        if not shape:
            return fn(t, *coords, p)
        if state["arrays"]:
            try:
                with np.errstate(all="ignore"):
                    out = fn(t, *coords, p)
                if _fits(out, shape):
                    return out
            except Exception:  # noqa: BLE001 (a float-only function fails in many ways on arrays)
                pass
            state["arrays"] = False
        results = [fn(_at(t, i, shape), *(_at(c, i, shape) for c in coords), _point_params(p, i, shape))
                   for i in np.ndindex(shape)]
        if isinstance(results[0], tuple):
            return tuple(np.array([float(r[k]) for r in results]).reshape(shape) for k in range(len(results[0])))
        return np.array([float(r) for r in results]).reshape(shape)

    wrapper._pointwise = True
    wrapper.per_point = lambda: not state["arrays"]  # the last call went point by point: priced higher
    wrapper.__doc__ = fn.__doc__
    wrapper.__wrapped__ = fn
    return wrapper


def _pointwise_bounds(fn: Callable) -> Callable:
    """``bounds(t, p)`` that also takes an array of times (see :func:`_pointwise`)."""
    def wrapper(t, p):
        shape = _shape(t, *p.values())
        if not shape:
            return fn(t, p)
        try:
            with np.errstate(all="ignore"):
                out = fn(t, p)
            if all(_fits(tuple(pair), shape) for pair in out.values()):
                return out
        except Exception:  # noqa: BLE001
            pass
        points = [fn(_at(t, i, shape), _point_params(p, i, shape)) for i in np.ndindex(shape)]
        return {name: tuple(np.array([float(pt[name][k]) for pt in points]).reshape(shape) for k in (0, 1))
                for name in points[0]}

    wrapper._pointwise = True
    wrapper.__wrapped__ = fn
    return wrapper


# ----------------------------------------------------------------------------- custom_law's guards

#: per family: (the control function's arguments, what it returns, V's arguments, V' claim's arguments)
_SIGNATURES = {
    "polar": (("t", "r", "gamma", "delta", "p"), "(v, omega)", ("t", "r", "gamma", "delta", "p"),
              ("t", "r", "gamma", "delta", "p")),
    "tv": (("t", "e1", "e2", "e3", "vd", "p"), "(u1, u2)", ("t", "e1", "e2", "e3", "p"),
           ("t", "e1", "e2", "e3", "vd", "p")),
    "dfl": (("t", "ex", "ey", "dex", "dey", "p"), "(u1, u2) = (x'', y'')", ("t", "ex", "ey", "dex", "dey", "p"),
            ("t", "ex", "ey", "dex", "dey", "p")),
}


class _UnsetParameter(ValueError):
    """``p["name"]`` of a name the law does not have (:class:`Params`); passes the guards unchanged."""


def _math_error(exc: BaseException) -> bool:
    """True for the errors plain Python math raises where numpy would return nan or inf
    (ZeroDivisionError, OverflowError, ``math.sqrt(-1)``'s "math domain error")."""
    return isinstance(exc, ArithmeticError) or (isinstance(exc, ValueError) and "math domain error" in str(exc))


def _check_signature(fn: Callable, role: str, args: tuple, key: str, family: str, tail: str = "") -> None:
    """``ValueError`` unless ``fn`` accepts ``len(args)`` positional arguments (``*args`` and defaults count)."""
    import inspect  # noqa: PLC0415

    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # a builtin without a signature: nothing to check
        return
    try:
        sig.bind(*args)
    except TypeError as exc:
        name = getattr(fn, "__name__", type(fn).__name__)
        raise ValueError(f"custom law {key}: {role} of family {family!r} must take {len(args)} arguments "
                         f"{role}({', '.join(args)}){tail}, but {name}{sig} does not: {exc}") from None


def _a(value) -> str:
    """"a float", "an int", "None": what ``value`` is, for a message."""
    if value is None:
        return "None"
    name = type(value).__name__
    return ("an " if name[:1] in "aeiouAEIOU" else "a ") + name


def _short(value, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _bad_number(value, shape: tuple) -> str | None:
    """Why ``value`` is not a real number or a real array broadcastable to ``shape`` (None: it is)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iuf":
            kind = {"b": "booleans", "c": "complex numbers"}.get(value.dtype.kind, f"dtype {value.dtype}")
            return f"an array of {kind}"
        if not shape and value.size == 1:
            return None
        try:
            np.broadcast_to(value, shape)
        except ValueError:
            return f"an array of shape {value.shape}, not broadcastable to the input shape {shape}"
        return None
    if _args.is_real(value):
        try:
            float(value)
        except OverflowError:  # an int beyond the float range
            return f"an integer too large for a float ({_short(value, 24)})"
        return None
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if isinstance(value, (complex, np.complexfloating)):
        return "a complex number"
    return _a(value)


def _control_output(out, shape: tuple, key: str, returns: str):
    """The pair ``out`` of a custom control function, checked: real numbers (or real arrays
    broadcastable to ``shape``); ``ValueError`` saying what came back and what must."""
    must = f"it must return {returns}: two real numbers, or two real arrays of the input's shape {shape}"
    if not shape:
        must = f"it must return {returns}: two real numbers"
    if isinstance(out, np.ndarray) and out.ndim >= 1 and out.shape[0] == 2 and (
            out.shape[1:] == shape or (not shape and out.ndim == 1)):
        pair = (out[0], out[1])
    elif isinstance(out, (tuple, list)) and len(out) == 2:
        pair = tuple(out)
    else:
        what = "None" if out is None else f"{_short(out)} ({_a(out)}" + (
            f" of length {len(out)})" if isinstance(out, (tuple, list))
            else f" of shape {out.shape})" if isinstance(out, np.ndarray) else ")")
        raise ValueError(f"custom law {key}: the control function returned {what}, {must}")
    for i, value in enumerate(pair):
        why = _bad_number(value, shape)
        if why is not None:
            raise ValueError(f"custom law {key}: the control function returned {_short(out)}, whose item {i} is "
                             f"{why}; {must}")
    if not shape:
        return tuple(float(np.asarray(v).reshape(-1)[0]) if isinstance(v, np.ndarray) else v for v in pair)
    return pair


def _custom_control(fn: Callable, key: str, family: str, params: Callable) -> Callable:
    """The control function of :func:`custom_law`, as the simulators call it.

    Like :func:`_pointwise` (a function that fails on arrays is called once per point), and
    at every point: an error of plain math (ZeroDivisionError, OverflowError, "math domain
    error") gives nan there, which the simulators' NaN handling reports (SimulationError,
    BoundViolation, batch status "failed"); any other exception (a bug in the function) is a
    ``ValueError`` naming the law, the exception, the time and the coordinates, chained to
    it; an output that is not a pair of real numbers (arrays) is a ``ValueError``.
    """
    state = {"arrays": True}
    names, returns = _SIGNATURES[family][0][1:-1], _SIGNATURES[family][1]

    def point(t, coords, p):
        try:
            out = fn(t, *coords, p)
        except _UnsetParameter:
            raise
        except Exception as exc:  # noqa: BLE001 (a student's function may raise anything)
            if _math_error(exc):
                return math.nan, math.nan
            where = ", ".join(f"{n} = {_short(c, 24)}" for n, c in zip(("t", *names), (t, *coords)))
            raise ValueError(f"custom law {key}: the control function raised {type(exc).__name__} at {where}: "
                             f"{exc} (a bug in the function? the exception it raised is chained above)") from exc
        return _control_output(out, (), key, returns)

    def wrapper(t, *args):
        *coords, p = args
        p = params(p)
        shape = _shape(t, *coords, *p.values())
        if not shape:
            return point(t, coords, p)
        # arrays first at every call (not remembered across calls, so that a run does not depend on
        # the runs before it); ``state`` says how the last call went, for the budgets' price
        try:
            with np.errstate(all="ignore"):
                out = _control_output(fn(t, *coords, p), shape, key, returns)
            state["arrays"] = True
            return out
        except Exception:  # noqa: BLE001 (a float-only function fails in many ways on arrays)
            state["arrays"] = False
        results = [point(_at(t, i, shape), tuple(_at(c, i, shape) for c in coords), _point_params(p, i, shape))
                   for i in np.ndindex(shape)]
        return tuple(np.array([r[k] for r in results], dtype=float).reshape(shape) for k in (0, 1))

    wrapper._pointwise = True
    wrapper.per_point = lambda: not state["arrays"]  # the last call went point by point: priced higher
    wrapper.__doc__ = fn.__doc__
    wrapper.__wrapped__ = fn
    return wrapper


def _bounds_output(out, key: str, coordinates: tuple, at_start: bool = False, shape: tuple | None = None) -> dict:
    """``out`` of a custom ``bounds(t, p)``, checked: a dict of the family's coordinates to
    (lower, upper) pairs of real numbers or real arrays (``at_start``: also lower < upper;
    ``shape``: the shape of the inputs, which an array bound must broadcast to)."""
    head = f"custom law {key}: bounds(t, p) must return a dict {{coordinate: (lower, upper)}}"
    if not isinstance(out, Mapping):
        raise ValueError(f"{head}, but it returned {_short(out)}" + ("" if out is None else f" ({_a(out)})"))
    for name, pair in out.items():
        if name not in coordinates:
            raise ValueError(f"{head}, with coordinates among {', '.join(coordinates)}; got {name!r}")
        if not (isinstance(pair, (tuple, list)) or (isinstance(pair, np.ndarray) and pair.ndim >= 1)) \
                or len(pair) != 2:
            raise ValueError(f"{head}: the bound on {name} is {_short(pair)}, not a pair (lower, upper)")
        for side, value in zip(("lower", "upper"), pair):
            why = _bad_number(value, np.shape(value) if shape is None else shape)
            if why is not None:
                raise ValueError(f"{head}: the {side} bound on {name} is {_short(value)}, {why}; it must be a "
                                 "real number (or a real array)")
        if at_start:
            with np.errstate(invalid="ignore"):
                ordered = np.all(np.asarray(pair[0], dtype=float) < np.asarray(pair[1], dtype=float))
            if not ordered:
                raise ValueError(f"{head} with lower < upper; at t = 0 the bound on {name} is {_short(tuple(pair))}")
    return dict(out)


def _custom_bounds(fn: Callable, key: str, coordinates: tuple, params: Callable) -> Callable:
    """The ``bounds`` of :func:`custom_law`: its output checked (:func:`_bounds_output`), an
    exception it raises reported as a ``ValueError`` naming it; arrays of times as :func:`_pointwise_bounds`."""
    def call(t, p):
        pp = params(p)
        try:
            out = fn(t, pp)
        except _UnsetParameter:
            raise
        except Exception as exc:  # noqa: BLE001
            raise ValueError(f"custom law {key}: bounds(t, p) raised {type(exc).__name__} at t = {_short(t, 24)}: "
                             f"{exc}") from exc
        try:  # the shape of the inputs: the time, and the parameters that differ per pose in a batch
            shape = np.broadcast_shapes(np.shape(t), *(np.shape(v) for v in pp.values()))
        except ValueError:
            shape = None
        return _bounds_output(out, key, coordinates, shape=shape)
    call.__doc__ = fn.__doc__
    return _pointwise_bounds(call)


# ----------------------------------------------------------------------------- helpers

def _positive(p: dict, names, eq: str) -> None:
    for name in names:
        value = p[name]
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} must be a positive finite number {eq}")


_check_M = pf.check_M  # 0 < M <= 1 (2.2): one definition, in pputils.performance


def _pp_r(t, r, rho0, rho_inf, l, M):
    """Prescribed-performance quantities for e = r (e(0) > 0 branch of T_b):
    (rho, alpha, eps, J, eps/e)."""
    rh = pf.rho(t, rho0, rho_inf, l)
    al = pf.alpha(t, rho0, rho_inf, l)
    eh = r / rh
    eps = pf.T_b(eh, M)
    J = pf.jacobian(eh, rh, M)
    return rh, al, eps, J, pf.eps_over_e(r, rh, M)


def _gamma_hat(t, gamma, p, s=""):
    rh = pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return rh, pf.alpha(t, p["rho0" + s], p["rho_inf" + s], p["l" + s]), gamma / rh


# ----------------------------------------------------------------------------- (2.17), (2.19) DFL

def dfl_2_17(t, ex, ey, dex, dey, p):
    """PD law on the linearized unicycle (2.17): u_i = -kp_i e_i - kd_i e_i'."""
    return -p["kp1"] * ex - p["kd1"] * dex, -p["kp2"] * ey - p["kd2"] * dey


def V_2_17(t, ex, ey, dex, dey, p):
    """A Lyapunov function for (2.17) (ours; the thesis gives none): sum of (kp_i e_i^2 + e_i'^2)/2."""
    return 0.5 * (p["kp1"] * ex**2 + dex**2 + p["kp2"] * ey**2 + dey**2)


def Vdot_2_17(t, ex, ey, dex, dey, p):
    """Its derivative along (2.17): -kd1 ex'^2 - kd2 ey'^2."""
    return -p["kd1"] * dex**2 - p["kd2"] * dey**2


def _dfl_pp(t, e, p, sign):
    rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
    eh = e / rh
    positive = sign >= 0
    return pf.T_b(eh, p["M"], positive), pf.jacobian(eh, rh, p["M"], positive)


def dfl_2_19(t, ex, ey, dex, dey, p):
    """DFL with prescribed performance on x and y (2.19).

    u = -K_v (e' + alpha e) - K_eps J_T eps - alpha' e - alpha e'. The sign of each
    e_i(0) picks the branch of T_b; it is stored in ``p["sx"]``, ``p["sy"]``.
    """
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    ald = pf.alpha_dot(t, p["rho0"], p["rho_inf"], p["l"])
    out = []
    for e, de, kd, keps, s in ((ex, dex, p["kd1"], p["keps1"], p["sx"]),
                               (ey, dey, p["kd2"], p["keps2"], p["sy"])):
        eps, J = _dfl_pp(t, e, p, s)
        out.append(-kd * (de + al * e) - keps * J * eps - ald * e - al * de)
    return out[0], out[1]


def V_2_19(t, ex, ey, dex, dey, p):
    """Lyapunov function (2.20): |e' + alpha e|^2 / 2 + eps^T K_eps eps / 2."""
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    epx, _ = _dfl_pp(t, ex, p, p["sx"])
    epy, _ = _dfl_pp(t, ey, p, p["sy"])
    return 0.5 * ((dex + al * ex) ** 2 + (dey + al * ey) ** 2) + 0.5 * (p["keps1"] * epx**2 + p["keps2"] * epy**2)


def Vdot_2_19(t, ex, ey, dex, dey, p):
    """The derivative claimed in (2.21): -e'^T K_v e' - alpha^2 e^T K_v e.

    Finding: along (2.19) the true derivative is -(e' + alpha e)^T K_v (e' + alpha e),
    which has the extra cross term -2 alpha e'^T K_v e (dropped in (B.1)). It is still
    <= 0, so the stability conclusion survives; only the printed expression is wrong.
    """
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    return -(p["kd1"] * dex**2 + p["kd2"] * dey**2) - al**2 * (p["kd1"] * ex**2 + p["kd2"] * ey**2)


def Vdot_2_19_true(t, ex, ey, dex, dey, p):
    """The derivative that (2.19) really gives: -(e' + alpha e)^T K_v (e' + alpha e)."""
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    return -p["kd1"] * (dex + al * ex) ** 2 - p["kd2"] * (dey + al * ey) ** 2


def _bounds_dfl(t, p):
    out = {}
    for name, s in (("ex", p["sx"]), ("ey", p["sy"])):
        out[name] = pf.bounds(t, p["rho0"], p["rho_inf"], p["l"], p["M"], 1.0 if s >= 0 else -1.0)
    return out


def _checks_dfl(p):
    _positive(p, ("kd1", "kd2", "keps1", "keps2"), "(2.18)")
    pf.check_performance(p["rho0"], p["rho_inf"], p["l"])
    _check_M(p["M"])
    if not (math.isfinite(p["xi0"]) and p["xi0"] != 0):
        raise ValueError(f"xi0 = {p['xi0']!r} must be finite and non-zero: the map from (u1, u2) "
                         "back to omega divides by xi = v (section 2.3)")


def _checks_dfl_pd(p):
    _positive(p, ("kp1", "kp2", "kd1", "kd2"), "(2.17)")
    if not (math.isfinite(p["xi0"]) and p["xi0"] != 0):
        raise ValueError(f"xi0 = {p['xi0']!r} must be finite and non-zero (section 2.3)")


#: xi(0): the component of the vector to the goal along the initial heading
_xi0_default = FromStart(lambda c0: c0["xi0"], "the distance to the goal along the initial heading")


# ----------------------------------------------------------------------------- (3.3)

def law_3_3(t, r, gamma, delta, p):
    """Polar-coordinate law of Aicardi et al. (3.3).

    v = k1 r cos(gamma); omega = k2 gamma + k1 (sin gamma cos gamma / gamma)(gamma + k3 delta),
    with sin(gamma)cos(gamma)/gamma -> 1 at gamma = 0.
    """
    v = p["k1"] * r * np.cos(gamma)
    w = p["k2"] * gamma + p["k1"] * sincos_over(gamma) * (gamma + p["k3"] * delta)
    return v, w


def V_3_3(t, r, gamma, delta, p):
    """V = (r^2 + gamma^2 + k3 delta^2) / 2 (section 3.1)."""
    return 0.5 * (r**2 + gamma**2 + p["k3"] * delta**2)


def Vdot_3_3(t, r, gamma, delta, p):
    """Claimed: V' = -k1 r^2 cos^2 gamma - k2 gamma^2 (section 3.1)."""
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] * gamma**2


# ----------------------------------------------------------------------------- (3.5)

def law_3_5(t, r, gamma, delta, p):
    """Prescribed performance on the distance r (3.5), with T = T_b.

    v = k1 eps cos(gamma) + k3 alpha r cos(gamma)
    omega = k2 gamma + (k1 eps/r + k3 alpha) (sin g cos g / g)(gamma + k3 delta)
            + k3 eps J alpha r sin^2(gamma)/gamma
    eps/r uses its limit E = (1+M)/(rho M) at r = 0 and sin^2(gamma)/gamma -> 0.
    """
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    rh, al, eps, J, eoe = _pp_r(t, r, p["rho0"], p["rho_inf"], p["l"], p["M"])
    c = np.cos(gamma)
    v = k1 * eps * c + k3 * al * r * c
    w = (k2 * gamma + (k1 * eoe + k3 * al) * sincos_over(gamma) * (gamma + k3 * delta)
         + k3 * eps * J * al * r * sin2_over(gamma))
    return v, w


def V_3_5(t, r, gamma, delta, p):
    """V = (eps^2 + gamma^2 + k3 delta^2) / 2 (3.4)."""
    eps = pf.T_b(r / pf.rho(t, p["rho0"], p["rho_inf"], p["l"]), p["M"])
    return 0.5 * (eps**2 + gamma**2 + p["k3"] * delta**2)


def Vdot_3_5(t, r, gamma, delta, p):
    """Claimed (3.6): -k1 eps^2 J cos^2 gamma - k2 gamma^2 - eps J alpha r (k3 - 1)."""
    rh, al, eps, J, _ = _pp_r(t, r, p["rho0"], p["rho_inf"], p["l"], p["M"])
    return -p["k1"] * eps**2 * J * np.cos(gamma) ** 2 - p["k2"] * gamma**2 - eps * J * al * r * (p["k3"] - 1.0)


def _bounds_r(t, p, s=""):
    rh = pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return -p["M" + s] * rh, rh


def _checks_3_5(p):
    _positive(p, ("k1", "k2", "k3"), "(3.5)")
    if p["k3"] < 1:
        raise ValueError(f"k3 = {p['k3']:g} must be >= 1: (3.6) is non-positive only for k3 >= 1")
    pf.check_performance(p["rho0"], p["rho_inf"], p["l"])
    _check_M(p["M"])


# ----------------------------------------------------------------------------- (3.9)

def law_3_9(t, r, gamma, delta, p):
    """Log-cos barrier on gamma (3.9): keeps gamma in (-pi/2, pi/2).

    v = k1 r cos(gamma); omega = k2 tan(gamma) + k1 (k3 delta + tan gamma) cos^2(gamma).
    """
    k1 = p["k1"]
    c = np.cos(gamma)
    tg = np.tan(gamma)
    return k1 * r * c, p["k2"] * tg + k1 * (p["k3"] * delta + tg) * c**2


def V_3_9(t, r, gamma, delta, p):
    """V = r^2/2 - ln cos(gamma) + k3 delta^2 / 2 (3.8)."""
    return 0.5 * r**2 - np.log(np.cos(gamma)) + 0.5 * p["k3"] * delta**2


def Vdot_3_9(t, r, gamma, delta, p):
    """Claimed (3.10): -k1 r^2 cos^2 gamma - k2 tan^2 gamma."""
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] * np.tan(gamma) ** 2


# ----------------------------------------------------------------------------- (3.13)

def _omega_3_13(t, r, gamma, delta, p, corrected):
    rh, al, gh = _gamma_hat(t, gamma, p)
    inner = np.tan(gh) if corrected else np.tan(gamma)
    return (p["k2"] * np.tan(gh) + gamma * al
            + p["k1"] * rh * (p["k3"] * delta + inner / rh) * np.cos(gamma) * np.cos(gh) * sin_ratio(gamma, rh))


def law_3_13(t, r, gamma, delta, p):
    """Time-varying bound on gamma (3.13), *as printed*.

    v = k1 r cos(gamma)
    omega = k2 tan(gh) + gamma alpha + k1 rho (k3 delta + tan(gamma)/rho) cos(gamma) cos(gh) sin(gamma)/sin(gh)
    with gh = gamma/rho(t) and sin(gamma)/sin(gh) -> rho at gamma = 0.

    Finding: with ``tan(gamma)`` in the bracket, V' = (3.14) + k1 sin(gamma)cos(gamma)(tan gh - tan gamma)/rho,
    which is positive for some poses once rho < 1; the claim (3.14) needs ``tan(gh)``
    there, as in (3.16). See ``3.13c``.
    """
    return p["k1"] * r * np.cos(gamma), _omega_3_13(t, r, gamma, delta, p, corrected=False)


def law_3_13c(t, r, gamma, delta, p):
    """Corrected (3.13): ``tan(gamma)/rho`` replaced by ``tan(gamma/rho)/rho`` in the bracket.

    This is the law that (C.22) gives when the cross term (k3 delta + tan(gh)/rho) sin(gamma) v / r
    is cancelled; with it V' equals (3.14) exactly.
    """
    return p["k1"] * r * np.cos(gamma), _omega_3_13(t, r, gamma, delta, p, corrected=True)


def V_3_13(t, r, gamma, delta, p):
    """V = r^2/2 - ln cos(gamma/rho) + k3 delta^2 / 2 (3.12)."""
    _, _, gh = _gamma_hat(t, gamma, p)
    return 0.5 * r**2 - np.log(np.cos(gh)) + 0.5 * p["k3"] * delta**2


def Vdot_3_13(t, r, gamma, delta, p):
    """Claimed (3.14): -k1 r^2 cos^2 gamma - (k2/rho) tan^2(gamma/rho)."""
    rh, _, gh = _gamma_hat(t, gamma, p)
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] / rh * np.tan(gh) ** 2


def _bounds_gamma_tv(t, p, s=""):
    b = HALF_PI * pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return -b, b


def _checks_3_13(p):
    _positive(p, ("k1", "k2", "k3"), "(3.13)")
    pf.check_performance(p["rho0"], p["rho_inf"], p["l"], eq="(3.11)")


# ----------------------------------------------------------------------------- (3.16)

def _law_3_16(t, r, gamma, delta, p, corrected):
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    _, al_r, eps, J, eoe = _pp_r(t, r, p["rho0_r"], p["rho_inf_r"], p["l_r"], p["M_r"])
    rg, al_g, gh = _gamma_hat(t, gamma, p, "_g")
    c = np.cos(gamma)
    ratio = sin_ratio(gamma, rg)
    v = k1 * c * eps * J + (1.0 if corrected else k3) * al_r * r * c
    w = (k2 * np.tan(gh) + al_g * gamma
         + rg * (k3 * delta + np.tan(gh) / rg) * (k1 * J * eoe + al_r) * np.cos(gh) * c * ratio)
    if corrected:
        w = w + rg * eps * J * al_r * r * np.sin(gamma) * ratio * np.cos(gh)
    return v, w


def law_3_16(t, r, gamma, delta, p):
    """Prescribed performance on r and a time-varying bound on gamma (3.16), *as printed*.

    v = k1 cos(gamma) eps J + k3 alpha_r r cos(gamma)
    omega = k2 tan(gh) + alpha_g gamma
            + rho_g (k3 delta + tan(gh)/rho_g)(k1 J eps/r + alpha_r) cos(gh) cos(gamma) sin(gamma)/sin(gh)

    Finding: V' = (3.17) + alpha_r eps J r (1 - k3 cos^2 gamma)
    + (k3 - 1) alpha_r (k3 delta + tan(gh)/rho_g) sin(gamma) cos(gamma).
    The k3 in v and the plain alpha_r in omega do not match, and the term
    eps J alpha_r r that v leaves behind is never cancelled. See ``3.16c``.
    """
    return _law_3_16(t, r, gamma, delta, p, corrected=False)


def law_3_16c(t, r, gamma, delta, p):
    """Corrected (3.16): V' equals (3.17) exactly.

    Two changes: v = k1 cos(gamma) eps J + alpha_r r cos(gamma) (k3 -> 1 in the alpha_r term,
    matching the alpha_r in omega), and omega gains the term
    rho_g eps J alpha_r r sin^2(gamma) cos(gh)/sin(gh), which cancels the
    eps J alpha_r r sin^2(gamma) that the alpha_r part of v leaves in V'. That term tends
    to 0 at gamma = 0 (sin^2(gamma)/sin(gh) -> 0), so omega stays bounded.
    """
    return _law_3_16(t, r, gamma, delta, p, corrected=True)


def V_3_16(t, r, gamma, delta, p):
    """V = eps^2/2 - ln cos(gamma/rho_g) + k3 delta^2/2 (3.15)."""
    eps = pf.T_b(r / pf.rho(t, p["rho0_r"], p["rho_inf_r"], p["l_r"]), p["M_r"])
    _, _, gh = _gamma_hat(t, gamma, p, "_g")
    return 0.5 * eps**2 - np.log(np.cos(gh)) + 0.5 * p["k3"] * delta**2


def Vdot_3_16(t, r, gamma, delta, p):
    """Claimed (3.17): -k1 eps^2 J^2 cos^2 gamma - (k2/rho_g) tan^2(gamma/rho_g)."""
    _, _, eps, J, _ = _pp_r(t, r, p["rho0_r"], p["rho_inf_r"], p["l_r"], p["M_r"])
    rg, _, gh = _gamma_hat(t, gamma, p, "_g")
    return -p["k1"] * eps**2 * J**2 * np.cos(gamma) ** 2 - p["k2"] / rg * np.tan(gh) ** 2


def _checks_3_16(p):
    _positive(p, ("k1", "k2", "k3"), "(3.16)")
    pf.check_performance(p["rho0_r"], p["rho_inf_r"], p["l_r"], suffix="_r")
    pf.check_performance(p["rho0_g"], p["rho_inf_g"], p["l_g"], suffix="_g", eq="(3.11)")
    _check_M(p["M_r"], "M_r")


# ----------------------------------------------------------------------------- chapter 4

def _schedule(vd, p):
    """Gain schedule (4.10)-(4.11) with omega_d = 0: k1 = k3 = 2 zeta sqrt(b) |v_d|, k2bar = b."""
    k = 2.0 * p["zeta"] * np.sqrt(p["b"] * vd * vd)
    return k, p["b"], k


def _gains_4_2(vd, p):
    if "zeta" in p:
        return _schedule(vd, p)
    return p["k1"], p["k2bar"], p["k3"]


def law_4_2(t, e1, e2, e3, vd, p):
    """Time-varying (Samson-type) law (4.1)-(4.2).

    u1 = -k1 e1; u2 = -k2bar v_d (sin e3 / e3) e2 - k3 e3. With the heating function the
    gains are the constants k1, k2bar, k3; with the oscillator they follow the schedule
    (4.10)-(4.11): k1 = k3 = 2 zeta sqrt(omega_d^2 + b v_d^2), k2bar = b.
    """
    k1, k2bar, k3 = _gains_4_2(vd, p)
    return -k1 * e1, -k2bar * vd * sin_over(e3) * e2 - k3 * e3


def V_4_2(t, e1, e2, e3, p):
    """V = k2bar (e1^2 + e2^2)/2 + e3^2/2 (4.6); with the oscillator k2bar = b."""
    k2bar = p["b"] if "zeta" in p else p["k2bar"]
    return 0.5 * k2bar * (e1**2 + e2**2) + 0.5 * e3**2


def Vdot_4_2(t, e1, e2, e3, vd, p):
    """Claimed (4.7): -k1 k2bar e1^2 - k3 e3^2."""
    k1, k2bar, k3 = _gains_4_2(vd, p)
    return -k1 * k2bar * e1**2 - k3 * e3**2


def law_4_13(t, e1, e2, e3, vd, p):
    """Pendulum-like Lyapunov function (4.12) and law (4.13).

    v = k1 e1 + v_d cos e3, omega = omega_d + v_d e2 / k3 + sin e3, i.e.
    u1 = -k1 e1, u2 = -v_d e2 / k3 - sin e3.
    """
    return -p["k1"] * e1, -vd * e2 / p["k3"] - np.sin(e3)


def V_4_13(t, e1, e2, e3, p):
    """V = (e1^2 + e2^2)/2 + k3 (1 - cos e3) (4.12)."""
    return 0.5 * (e1**2 + e2**2) + p["k3"] * (1.0 - np.cos(e3))


def Vdot_4_13(t, e1, e2, e3, vd, p):
    """Claimed (4.14): -k1 e1^2 - k3 sin^2 e3."""
    return -p["k1"] * e1**2 - p["k3"] * np.sin(e3) ** 2


def law_4_17(t, e1, e2, e3, vd, p):
    """Log-cos bound on e3 (4.17): u1 = -k1 e1, u2 = -(k2/k3) v_d e2 cos e3 - tan e3."""
    return -p["k1"] * e1, -p["k2"] / p["k3"] * vd * e2 * np.cos(e3) - np.tan(e3)


def V_4_17(t, e1, e2, e3, p):
    """V = k2 (e1^2 + e2^2)/2 - k3 ln cos e3 (4.16)."""
    return 0.5 * p["k2"] * (e1**2 + e2**2) - p["k3"] * np.log(np.cos(e3))


def Vdot_4_17(t, e1, e2, e3, vd, p):
    """Claimed (4.18): -k1 k2 e1^2 - k3 tan^2 e3."""
    return -p["k1"] * p["k2"] * e1**2 - p["k3"] * np.tan(e3) ** 2


def law_4_20(t, e1, e2, e3, vd, p):
    """Constant bound rho_bar on e3 (4.20).

    u1 = -k1 e1; u2 = -(k2 rho_bar/k3) v_d e2 (cos eh / sin eh) sin e3 - tan eh, eh = e3/rho_bar,
    with sin(e3)/sin(eh) -> rho_bar at e3 = 0.
    """
    rb = p["rho_bar"]
    eh = e3 / rb
    return (-p["k1"] * e1,
            -p["k2"] * rb / p["k3"] * vd * e2 * np.cos(eh) * sin_ratio(e3, rb) - np.tan(eh))


def V_4_20(t, e1, e2, e3, p):
    """V = k2 (e1^2 + e2^2)/2 - k3 ln cos(e3/rho_bar) (4.19)."""
    return 0.5 * p["k2"] * (e1**2 + e2**2) - p["k3"] * np.log(np.cos(e3 / p["rho_bar"]))


def Vdot_4_20(t, e1, e2, e3, vd, p):
    """Claimed (4.21): -k1 k2 e1^2 - (k3/rho_bar) tan^2(e3/rho_bar)."""
    rb = p["rho_bar"]
    return -p["k1"] * p["k2"] * e1**2 - p["k3"] / rb * np.tan(e3 / rb) ** 2


def law_4_23(t, e1, e2, e3, vd, p):
    """Time-varying bound rho(t) on e3 (4.23).

    u1 = -k1 e1; u2 = -e3 alpha - (k2 rho/k3) v_d e2 (cos eh/sin eh) sin e3 - tan eh, eh = e3/rho(t).
    """
    rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    eh = e3 / rh
    return (-p["k1"] * e1,
            -e3 * al - p["k2"] * rh / p["k3"] * vd * e2 * np.cos(eh) * sin_ratio(e3, rh) - np.tan(eh))


def V_4_23(t, e1, e2, e3, p):
    """V = k2 (e1^2 + e2^2)/2 - k3 ln cos(e3/rho(t)) (4.22)."""
    rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
    return 0.5 * p["k2"] * (e1**2 + e2**2) - p["k3"] * np.log(np.cos(e3 / rh))


def Vdot_4_23(t, e1, e2, e3, vd, p):
    """Claimed (4.24): -k1 k2 e1^2 - (k3/rho) tan^2(e3/rho)."""
    rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
    return -p["k1"] * p["k2"] * e1**2 - p["k3"] / rh * np.tan(e3 / rh) ** 2


def _checks_tv(names, eq):
    def check(p):
        if "zeta" in p:
            if not (math.isfinite(p["zeta"]) and 0 < p["zeta"] < 1):
                raise ValueError(f"zeta = {p['zeta']!r} must be in (0, 1) (4.11)")
            _positive(p, ("b",), "(4.11)")
        else:
            _positive(p, names, eq)
        if "rho_bar" in p:
            _positive(p, ("rho_bar",), "(4.19)")
        if "rho0" in p:
            pf.check_performance(p["rho0"], p["rho_inf"], p["l"], eq="(4.22)")
    return check


# ----------------------------------------------------------------------------- defaults

def _r0_times(f):
    return FromStart(lambda c0: f * c0["r"], f"{f:g} r(0)")


_HEATING = {"k4": 1.0, "k5": 50.0, "xd0": 0.0}


def _oscillator(kd, kn2):
    # x_d(0) = x(0) in the goal frame, v_d(0) = 0: the reference starts abreast of the robot, at rest
    return {"kd": kd, "kn2": kn2, "xd0": FromStart(lambda c0: c0["xg"], "x(0) in the goal frame"), "vd0": 0.0}


_RHO0 = 0.5 * np.pi

LAWS: dict[str, Law] = {}


def _add(law: Law) -> None:
    LAWS[law.key] = law


# Each entry holds everything about its law (keyword arguments, in this order):
#   key, title, family, control, lyapunov, vdot_claim, equations, defaults, t_final, bounds,
#   checks, claim_holds, note, regulates_heading, references,
#   integrator   (method, rtol, measured error) per reference, chosen by ``python -m bench.run``:
#                at q0 = (-1, -1, 0), the fastest of LSODA, DOP853, RK45 and Radau at rtol 1e-6 ... 1e-10
#                (atol = rtol/100) within 3e-7 of a DOP853 rtol 1e-12 reference (see pputils.simulation);
#   gain_ranges  per reference, the boxes the Monte Carlo study draws the free parameters from
#                (name -> (low, high, "log" | "lin"), inside the ranges the thesis states);
#   turtlesim_t_final  simulated time of the law's chapter-5 turtlesim figures (ours; the thesis
#                does not say), None for a law chapter 5 does not run.
# tests/test_pputils.py fails, naming the law, when an entry lacks one of its companions.

_DFL_DEFAULTS = {"none": {"kd1": 2.0, "kd2": 2.0, "keps1": 1.0, "keps2": 1.0,
                          "rho0": FromStart(lambda c0: c0["dfl_rho0"], "2 max(|x(0)|, |y(0)|) in the goal frame"), "rho_inf": 0.05, "l": 1.0, "M": 0.5,
                          "xi0": _xi0_default}}

_add(Law(key="2.17", title="DFL with a PD law on x, y (no bounds)", family="dfl",
         control=dfl_2_17, lyapunov=V_2_17, vdot_claim=Vdot_2_17,
         equations={"law": "(2.17)", "lyapunov": "ours", "claim": "ours"},
         defaults={"none": {"kp1": 1.0, "kp2": 1.0, "kd1": 2.0, "kd2": 2.0, "xi0": _xi0_default}},
         t_final={"none": 15.0}, checks=_checks_dfl_pd, regulates_heading=False,
         note="Baseline for (2.19); the thesis gives no Lyapunov function for it, this one is ours.",
         integrator={"none": ("DOP853", 1e-8, 1.4e-7)}))
_add(Law(key="2.19", title="DFL with prescribed performance on x and y", family="dfl",
         control=dfl_2_19, lyapunov=V_2_19, vdot_claim=Vdot_2_19,
         equations={"law": "(2.19)", "lyapunov": "(2.20)", "claim": "(2.21)", "bound": "(2.2)"},
         defaults=_DFL_DEFAULTS, t_final={"none": 15.0}, bounds=_bounds_dfl, checks=_checks_dfl,
         claim_holds=False, regulates_heading=False,
         note="V' = -(e'+alpha e)^T K_v (e'+alpha e) <= 0: the printed (2.21) drops -2 alpha e'^T K_v e; "
              "the law is fine and needs no correction.",
         integrator={"none": ("DOP853", 1e-10, 5.2e-8)},
         gain_ranges={"none": {"kd1": (0.5, 5, "log"), "kd2": (0.5, 5, "log"), "keps1": (0.2, 5, "log"),
                               "keps2": (0.2, 5, "log"), "l": (0.3, 3, "log"), "rho_inf": (0.01, 0.2, "log"),
                               "M": (0.05, 1, "lin")}}))
_add(Law(key="3.3", title="polar-coordinate law (Aicardi et al.)", family="polar",
         control=law_3_3, lyapunov=V_3_3, vdot_claim=Vdot_3_3,
         equations={"law": "(3.3)", "lyapunov": "section 3.1", "claim": "section 3.1"},
         defaults={"none": {"k1": 1.0, "k2": 3.0, "k3": 2.0}}, t_final={"none": 12.0},
         checks=lambda p: _positive(p, ("k1", "k2", "k3"), "(3.3)"),
         integrator={"none": ("DOP853", 1e-8, 1.4e-7)}, turtlesim_t_final=12.0))
_add(Law(key="3.5", title="prescribed performance on the distance r", family="polar",
         control=law_3_5, lyapunov=V_3_5, vdot_claim=Vdot_3_5,
         equations={"law": "(3.5)", "lyapunov": "(3.4)", "claim": "(3.6)", "bound": "(2.2)"},
         defaults={"none": {"k1": 0.02, "k2": 20.0, "k3": 2.0, "rho0": _r0_times(2.0), "rho_inf": 0.01, "l": 3.0,
                            "M": 0.1}},
         t_final={"none": 8.0}, bounds=lambda t, p: {"r": _bounds_r(t, p)}, checks=_checks_3_5,
         integrator={"none": ("DOP853", 1e-7, 2.0e-7)},
         gain_ranges={"none": {"k1": (0.01, 1, "log"), "k2": (1, 30, "log"), "k3": (1, 6, "lin"),
                               "l": (0.5, 5, "log"), "rho_inf": (0.005, 0.1, "log"), "M": (0.05, 1, "lin")}},
         turtlesim_t_final=4.0))
_add(Law(key="3.9", title="log-cos barrier keeping gamma in (-pi/2, pi/2)", family="polar",
         control=law_3_9, lyapunov=V_3_9, vdot_claim=Vdot_3_9,
         equations={"law": "(3.9)", "lyapunov": "(3.8)", "claim": "(3.10)", "bound": "(3.8)"},
         defaults={"none": {"k1": 1.0, "k2": 3.0, "k3": 2.0}}, t_final={"none": 12.0},
         bounds=lambda t, p: {"gamma": (-HALF_PI + 0 * t, HALF_PI + 0 * t)},
         checks=lambda p: _positive(p, ("k1", "k2", "k3"), "(3.9)"),
         integrator={"none": ("LSODA", 1e-7, 1.0e-7)},
         gain_ranges={"none": {"k1": (0.3, 3, "log"), "k2": (0.5, 10, "log"), "k3": (0.5, 8, "log")}}))
_D313 = {"none": {"k1": 1.0, "k2": 0.05, "k3": 7.0, "rho0": _RHO0, "rho_inf": 0.1, "l": 2.0}}
_G313 = {"none": {"k1": (0.3, 3, "log"), "k2": (0.02, 2, "log"), "k3": (1, 10, "log"),
                  "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"), "l": (0.5, 4, "log")}}
_add(Law(key="3.13", title="time-varying bound on gamma (as printed)", family="polar",
         control=law_3_13, lyapunov=V_3_13, vdot_claim=Vdot_3_13,
         equations={"law": "(3.13)", "lyapunov": "(3.12)", "claim": "(3.14)", "bound": "(3.12)"},
         defaults=_D313, t_final={"none": 30.0}, bounds=lambda t, p: {"gamma": _bounds_gamma_tv(t, p)},
         checks=_checks_3_13, claim_holds=False, note="tan(gamma) in the bracket should be tan(gamma/rho): see 3.13c.",
         integrator={"none": ("DOP853", 1e-8, 1.1e-7)}, gain_ranges=_G313, turtlesim_t_final=15.0))
_add(Law(key="3.13c", title="time-varying bound on gamma (corrected)", family="polar",
         control=law_3_13c, lyapunov=V_3_13, vdot_claim=Vdot_3_13,
         equations={"law": "(3.13) corrected", "lyapunov": "(3.12)", "claim": "(3.14)", "bound": "(3.12)"},
         defaults=_D313, t_final={"none": 30.0}, bounds=lambda t, p: {"gamma": _bounds_gamma_tv(t, p)},
         checks=_checks_3_13, note="tan(gamma)/rho replaced by tan(gamma/rho)/rho in omega.",
         integrator={"none": ("DOP853", 1e-7, 5.2e-8)}, gain_ranges=_G313, turtlesim_t_final=15.0))
_D316 = {"none": {"k1": 1.0, "k2": 20.0, "k3": 2.0, "rho0_g": _RHO0, "rho_inf_g": 0.01, "l_g": 4.0,
                  "rho0_r": _r0_times(2.0), "rho_inf_r": 0.01, "l_r": 3.0, "M_r": 0.1}}
_B316 = lambda t, p: {"r": _bounds_r(t, p, "_r"), "gamma": _bounds_gamma_tv(t, p, "_g")}  # noqa: E731
_G316 = {"none": {"k1": (0.3, 3, "log"), "k2": (2, 30, "log"), "k3": (1, 5, "lin"), "rho0_g": (1.2, np.pi / 2, "lin"),
                  "rho_inf_g": (0.01, 0.2, "log"), "l_g": (1, 5, "log"), "rho_inf_r": (0.005, 0.1, "log"),
                  "l_r": (0.5, 4, "log"), "M_r": (0.05, 1, "lin")}}
_add(Law(key="3.16", title="prescribed performance on r and a time-varying bound on gamma (as printed)",
         family="polar", control=law_3_16, lyapunov=V_3_16, vdot_claim=Vdot_3_16,
         equations={"law": "(3.16)", "lyapunov": "(3.15)", "claim": "(3.17)", "bound": "(3.15), (2.2)"},
         defaults=_D316, t_final={"none": 6.0}, bounds=_B316, checks=_checks_3_16, claim_holds=False,
         note="v and omega do not match; an eps J alpha_r r term is left in V': see 3.16c.",
         integrator={"none": ("LSODA", 1e-7, 2.4e-7)}, gain_ranges=_G316, turtlesim_t_final=3.0))
_add(Law(key="3.16c", title="prescribed performance on r and a time-varying bound on gamma (corrected)",
         family="polar", control=law_3_16c, lyapunov=V_3_16, vdot_claim=Vdot_3_16,
         equations={"law": "(3.16) corrected", "lyapunov": "(3.15)", "claim": "(3.17)", "bound": "(3.15), (2.2)"},
         defaults=_D316, t_final={"none": 6.0}, bounds=_B316, checks=_checks_3_16,
         note="k3 alpha_r -> alpha_r in v; omega + rho_g eps J alpha_r r sin^2(gamma) cos(gh)/sin(gh).",
         integrator={"none": ("DOP853", 1e-7, 1.7e-7)}, gain_ranges=_G316, turtlesim_t_final=3.0))

_TV = ("heating", "oscillator")
_add(Law(key="4.2", title="time-varying law (Samson type)", family="tv",
         control=law_4_2, lyapunov=V_4_2, vdot_claim=Vdot_4_2,
         equations={"law": "(4.1)-(4.2)", "lyapunov": "(4.6)", "claim": "(4.7)"},
         defaults={"heating": {"k1": 0.5, "k2bar": 2.0, "k3": 1.0, **_HEATING},
                   "oscillator": {"zeta": 0.9, "b": 18.0, **_oscillator(0.4, 2.0)}},
         t_final={"heating": 60.0, "oscillator": 30.0}, checks=_checks_tv(("k1", "k2bar", "k3"), "(4.2)"),
         references=_TV,
         integrator={"heating": ("DOP853", 1e-7, 1.7e-7), "oscillator": ("DOP853", 1e-7, 2.1e-7)}))
_add(Law(key="4.13", title="pendulum-like Lyapunov function", family="tv",
         control=law_4_13, lyapunov=V_4_13, vdot_claim=Vdot_4_13,
         equations={"law": "(4.13)", "lyapunov": "(4.12)", "claim": "(4.14)"},
         defaults={"heating": {"k1": 0.5, "k3": 1.0, **_HEATING},
                   "oscillator": {"k1": 0.5, "k3": 0.1, **_oscillator(0.48, 1.6)}},
         t_final={"heating": 60.0, "oscillator": 30.0}, checks=_checks_tv(("k1", "k3"), "(4.13)"), references=_TV,
         note="Figs 4.3-4.4 also list k2bar, which (4.13) does not contain.",
         integrator={"heating": ("DOP853", 1e-7, 6.6e-8), "oscillator": ("LSODA", 1e-7, 1.0e-7)}))
_add(Law(key="4.17", title="log-cos bound on e3", family="tv",
         control=law_4_17, lyapunov=V_4_17, vdot_claim=Vdot_4_17,
         equations={"law": "(4.17)", "lyapunov": "(4.16)", "claim": "(4.18)", "bound": "(4.16)"},
         defaults={"heating": {"k1": 0.5, "k2": 1.0, "k3": 0.1, **_HEATING},
                   "oscillator": {"k1": 2.0, "k2": 2.0, "k3": 0.08, **_oscillator(1.0, 2.0)}},
         t_final={"heating": 60.0, "oscillator": 30.0},
         bounds=lambda t, p: {"e3": (-HALF_PI + 0 * t, HALF_PI + 0 * t)},
         checks=_checks_tv(("k1", "k2", "k3"), "(4.17)"), references=_TV,
         integrator={"heating": ("DOP853", 1e-9, 1.1e-8), "oscillator": ("DOP853", 1e-8, 1.7e-7)},
         gain_ranges={"heating": {"k1": (0.2, 2, "log"), "k2": (0.5, 3, "log"), "k3": (0.05, 0.5, "log"),
                                  "k4": (0.3, 3, "log"), "k5": (10, 100, "log")},
                      "oscillator": {"k1": (0.5, 4, "log"), "k2": (0.5, 4, "log"), "k3": (0.04, 0.4, "log"),
                                     "kn2": (0.5, 3, "log"), "kd_frac": (0.1, 0.9, "lin")}}))
_add(Law(key="4.20", title="constant bound rho_bar on e3", family="tv",
         control=law_4_20, lyapunov=V_4_20, vdot_claim=Vdot_4_20,
         equations={"law": "(4.20)", "lyapunov": "(4.19)", "claim": "(4.21)", "bound": "(4.19)"},
         defaults={"heating": {"rho_bar": 0.5, "k1": 1.0, "k2": 5.0, "k3": 0.1, **_HEATING},
                   "oscillator": {"rho_bar": 0.5, "k1": 2.0, "k2": 3.0, "k3": 0.7, **_oscillator(0.1, 0.2)}},
         t_final={"heating": 60.0, "oscillator": 60.0},
         bounds=lambda t, p: {"e3": (-HALF_PI * p["rho_bar"] + 0 * t, HALF_PI * p["rho_bar"] + 0 * t)},
         checks=_checks_tv(("k1", "k2", "k3"), "(4.20)"), references=_TV,
         integrator={"heating": ("DOP853", 1e-8, 3.8e-8), "oscillator": ("DOP853", 1e-8, 1.6e-7)},
         gain_ranges={"heating": {"k1": (0.3, 3, "log"), "k2": (1, 10, "log"), "k3": (0.05, 0.5, "log"),
                                  "rho_bar": (0.4, 1, "lin"), "k4": (0.3, 3, "log"), "k5": (10, 100, "log")},
                      "oscillator": {"k1": (0.5, 4, "log"), "k2": (1, 6, "log"), "k3": (0.2, 2, "log"),
                                     "rho_bar": (0.4, 1, "lin"), "kn2": (0.1, 2, "log"),
                                     "kd_frac": (0.05, 0.9, "lin")}}))
_add(Law(key="4.23", title="time-varying bound rho(t) on e3", family="tv",
         control=law_4_23, lyapunov=V_4_23, vdot_claim=Vdot_4_23,
         equations={"law": "(4.23)", "lyapunov": "(4.22)", "claim": "(4.24)", "bound": "(4.22)"},
         defaults={"heating": {"rho0": _RHO0, "rho_inf": 0.1, "l": 3.0, "k1": 10.0, "k2": 50.0, "k3": 0.1,
                               "k4": 0.8, "k5": 70.0, "xd0": 0.0},
                   "oscillator": {"rho0": _RHO0, "rho_inf": 0.1, "l": 3.0, "k1": 7.0, "k2": 15.0, "k3": 0.4,
                                  **_oscillator(0.8 * _RHO0, 1.6 * _RHO0)}},
         t_final={"heating": 60.0, "oscillator": 30.0},
         bounds=lambda t, p: {"e3": _bounds_gamma_tv(t, p)},
         checks=_checks_tv(("k1", "k2", "k3"), "(4.23)"), references=_TV,
         note="Defaults are the captions of Figs 4.12-4.13; the text of section 4.4.2 gives other gains.",
         integrator={"heating": ("LSODA", 1e-7, 1.0e-7), "oscillator": ("DOP853", 1e-8, 1.6e-8)},
         gain_ranges={"heating": {"k1": (2, 15, "log"), "k2": (8, 60, "log"), "k3": (0.05, 0.5, "log"),
                                  "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"), "l": (1, 4, "log"),
                                  "k4": (0.3, 1.5, "log"), "k5": (30, 100, "log")},
                      "oscillator": {"k1": (2, 10, "log"), "k2": (5, 30, "log"), "k3": (0.1, 1, "log"),
                                     "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"),
                                     "l": (1, 4, "log"), "kn2": (0.5, 3, "log"), "kd_frac": (0.1, 0.9, "lin")}}))


# ----------------------------------------------------------------------------- derived sets

def cases(laws: "Mapping[str, Law] | None" = None) -> list[tuple[str, str | None]]:
    """Every (law, reference) pair of the registry: reference None for the laws without a generator.

    Parameters
    ----------
    laws : mapping of str to Law, optional
        The registry to list; default :data:`LAWS`.

    Returns
    -------
    list of (str, str or None)
        ``(key, reference)`` for each law and each of its :attr:`Law.references`, in registry
        order; the reference ``"none"`` is given as None.
    """
    laws = LAWS if laws is None else laws
    return [(k, None if r == "none" else r) for k, law in laws.items() for r in law.references]


def polar_laws() -> tuple[str, ...]:
    """Keys of the chapter-3 laws (family ``"polar"``)."""
    return tuple(k for k, law in LAWS.items() if law.family == "polar")


def bounded_cases() -> tuple[tuple[str, str | None], ...]:
    """(law, reference) pairs whose law guarantees a bound: the Monte Carlo certification set."""
    return tuple((k, r) for k, r in cases() if LAWS[k].bounds is not None)


def missing_companions(law: Law) -> list[str]:
    """What a registry entry lacks, as phrases naming it (empty when the entry is complete).

    Every reference needs defaults, a default t_final and a measured integrator choice; a law
    with bounds needs Monte Carlo ``gain_ranges`` for every reference. (The symbolic check of
    :mod:`pputils.verification.symbolic` is looked up by the tests, which import sympy.)

    Parameters
    ----------
    law : Law
        The registry entry (or a :func:`custom_law`) to inspect.

    Returns
    -------
    list of str
        One phrase per missing piece (e.g. ``"integrator for reference 'heating'"``), and one per
        ``gain_ranges`` table naming parameters the law's defaults do not have.
    """
    out = []
    for ref in law.references:
        for what, table in (("defaults", law.defaults), ("t_final", law.t_final), ("integrator", law.integrator)):
            if ref not in table:
                out.append(f"{what} for reference {ref!r}")
        if law.bounds is not None and ref not in law.gain_ranges:
            out.append(f"Monte Carlo gain_ranges for reference {ref!r} (the law has bounds)")
    for ref in law.gain_ranges:
        unknown = set(law.gain_ranges[ref]) - set(law.defaults.get(ref, {})) - {"kd_frac"}
        if unknown:
            out.append(f"gain_ranges[{ref!r}] names unknown parameter(s) {', '.join(sorted(unknown))}")
    return out


def turtlesim_laws(bounded: bool = False) -> tuple[str, ...]:
    """Keys of the laws chapter 5 runs on turtlesim (``turtlesim_t_final`` set); only bounded ones if asked.

    Parameters
    ----------
    bounded : bool, optional
        If True, keep only the laws that guarantee performance bounds (``bounds`` set);
        default False (all of them).

    Returns
    -------
    tuple of str
        The law keys, in registry order.
    """
    return tuple(k for k, law in LAWS.items()
                 if law.turtlesim_t_final is not None and (law.bounds is not None or not bounded))


#: Settings printed in the *text* of section 4.4.2 for Figs 4.12-4.13 (the captions differ).
TEXT_SETTINGS_4_23 = {
    "heating": {"k1": 2.0, "k2": 8.5, "k3": 0.2, "k4": 0.5 / _RHO0, "k5": 50.0},
    "oscillator": {"k1": 2.0, "k2": 8.5, "k3": 0.2, "kd": 0.5, "kn2": 1.0},
}


def get_law(key: "str | Law") -> Law:
    """Look a law up by key; ``ValueError`` lists the known keys for an unknown one.

    Parameters
    ----------
    key : str or Law
        The thesis' equation number as a string (``"3.16"``, ``"4.20"``); a :class:`Law`
        is returned as it is.

    Returns
    -------
    Law
        The registry entry.

    Raises
    ------
    ValueError
        For an unknown key, or a key that is not a string (``4.20`` would become ``"4.2"``).

    Examples
    --------
    >>> get_law("3.16").key
    '3.16'
    >>> get_law(4.20)
    Traceback (most recent call last):
        ...
    ValueError: a law key must be a string such as '4.20', got 4.2 (float); known keys: ...
    """
    if isinstance(key, Law):
        return key
    if not isinstance(key, str):  # 4.20 would silently become "4.2"
        raise ValueError(f"a law key must be a string such as '4.20', got {key!r} ({type(key).__name__}); "
                         f"known keys: {', '.join(LAWS)}")
    try:
        return LAWS[key]
    except KeyError:
        raise ValueError(f"unknown law key {key!r}; known keys: {', '.join(LAWS)}") from None


# ----------------------------------------------------------------------------- parameter meanings

#: What each parameter name means and where the thesis defines it (None: the law's own equation).
_MEANINGS: dict[str, tuple[str, str | None]] = {
    "k2bar": ("gain of the lateral error e2 in u2", None),
    "zeta": ("damping ratio of the gain schedule", "(4.10)-(4.11)"),
    "b": ("gain schedule constant: k2bar = b", "(4.10)-(4.11)"),
    "k4": ("heating function: decay rate of the reference, v_d = -k4 x_d + g", "(4.4)"),
    "k5": ("heating function: steepness of g = tanh(k5 e2 / 2) sin t", "(4.4)"),
    "kd": ("oscillator damping k_d", "(4.8)"),
    "kn2": ("oscillator stiffness k_N^2", "(4.8)"),
    "vd0": ("initial velocity of the reference", "(4.9)"),
    "rho_bar": ("constant bound: |e3| < (pi/2) rho_bar", "(4.19)"),
    "kp1": ("proportional gain on x", "(2.17)"), "kp2": ("proportional gain on y", "(2.17)"),
    "keps1": ("weight of the transformed error of x", "(2.19)"),
    "keps2": ("weight of the transformed error of y", "(2.19)"),
    "xi0": ("initial value of the integrator xi = v of the linearization (non-zero)", "section 2.3"),
    "M": ("overshoot range: the lower bound is -M rho(t) (0 < M <= 1)", "(2.2)"),
}
_GAINS = {"polar": {"k1": "gain of the driving velocity v", "k2": "gain of the steering term in gamma",
                    "k3": "weight of the heading angle delta"},
          "tv": {"k1": "gain on the longitudinal error e1 (u1 = -k1 e1)", "k2": "gain of the lateral error e2 in u2",
                 "k3": "weight of the heading error e3"}}
_OF = {"": "", "_r": " (bound on r)", "_g": " (bound on gamma)"}


def _meaning(law: Law, name: str, reference: str) -> tuple[str, str]:
    """(meaning, equation) of parameter ``name`` of ``law``."""
    own = law.equations.get("law", "")
    if law.equations.get("law") == "yours":
        return "a parameter of your law", "(yours)"
    if name in _GAINS.get(law.family, {}):
        return _GAINS[law.family][name], own
    if name in ("kd1", "kd2"):
        return f"derivative gain on {'xy'[int(name[-1]) - 1]}", own
    if name == "xd0":
        return "initial position x_d(0) of the reference", "(4.4)" if reference == "heating" else "(4.9)"
    base, suffix = name, ""
    for suf in ("_r", "_g"):
        if name.endswith(suf):
            base, suffix = name[:-2], suf
    bound = {"_r": "(2.2)", "_g": "(3.15)"}.get(suffix) or law.equations.get("bound", "(2.2)").split(",")[0]
    if law.family == "tv" and base in ("rho0", "rho_inf", "l"):
        bound = "(4.22)"
    what = {"rho0": "initial value rho(0) of the performance function", "rho_inf": "limit of rho(t) as t grows",
            "l": "decay rate of rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf"}
    if base in what:
        return what[base] + _OF[suffix], bound
    if base == "M":
        return _MEANINGS["M"][0] + _OF[suffix], "(2.2)"
    meaning, eq = _MEANINGS.get(name, ("parameter of the law", None))
    return meaning, eq or own


def custom_law(control: Callable, *, family: str = "polar", params: Mapping[str, float] | None = None,
               lyapunov: Callable | None = None, vdot_claim: Callable | None = None,
               bounds: Callable | None = None, t_final: float = 15.0, key: str = "custom",
               title: str = "a law of your own", checks: Callable | None = None,
               regulates_heading: bool | None = None) -> Law:
    """Wrap your own control function as a :class:`Law` that :func:`pputils.simulate` accepts.

    Parameters
    ----------
    control : callable
        ``family="polar"``: ``control(t, r, gamma, delta, p) -> (v, omega)`` (chapter 3).
        ``family="tv"``: ``control(t, e1, e2, e3, vd, p) -> (u1, u2)``, applied through (4.1)
        as v = vd cos e3 - u1, omega = -u2; simulate it with ``reference="heating"`` (4.4,
        the default) or ``"oscillator"`` (4.8)-(4.9), whose parameters (k4, k5, xd0 or kd,
        kn2, xd0, vd0) are added to yours.
        ``family="dfl"``: ``control(t, ex, ey, dex, dey, p) -> (u1, u2)`` = (x'', y'') of the
        linearized unicycle (section 2.3); the simulator adds the integrator xi = v, whose
        initial value is the parameter ``xi0`` (default: the distance to the goal along the
        initial heading; it must not be 0, since omega = (u2 cos theta - u1 sin theta) / xi).
        ``p`` holds your ``params`` (plus those above); ``p["name"]`` of a name you did not
        declare raises ``ValueError``. The function may use numpy or plain ``math`` and
        ``if``: one that does not accept arrays is called once per point. Its signature is
        checked when the law is built (``ValueError`` stating the family's). It must return
        two real numbers (or real arrays of the input's shape); anything else is a
        ``ValueError`` when it is called. Where plain math fails (ZeroDivisionError,
        OverflowError, ``math.sqrt(-1)``) the input is taken as nan, which stops the run as
        any non-finite input does (:class:`~pputils.SimulationError`, a batch's status
        ``"failed"``); any other exception it raises (a bug) is reported as a ``ValueError``
        naming it, the time and the coordinates, with the original exception chained.
    family : {"polar", "tv", "dfl"}
        Which coordinates ``control`` takes (see above).
    params : dict of str to float, optional
        Parameter names and default values (finite real numbers). ``simulate(law, q0, name=value)`` overrides a
        declared name; any other name is refused.
    lyapunov, vdot_claim : callable, optional
        Your V and claimed V' (the law's arguments without ``vd``, except in vdot_claim of
        ``"tv"``); default 0.
    bounds : callable, optional
        ``bounds(t, p) -> {coordinate: (lower, upper)}``, coordinates named as in
        ``control`` (``"polar"``: r, gamma, delta; ``"tv"``: e1, e2, e3; ``"dfl"``: ex, ey,
        dex, dey, xi), each ``(lower, upper)`` real numbers (or arrays of ``t``'s shape) with
        lower < upper. The start must lie strictly inside, and the run stops with
        :class:`~pputils.BoundViolation` on a crossing. It is called once at t = 0 with the
        default parameters when the law is built, to check its output.
    t_final : float
        Default simulated time (s).
    checks : callable, optional
        ``checks(p)`` raising ``ValueError`` for a parameter out of range (any other
        exception it raises is reported as a ``ValueError`` naming it).
    regulates_heading : bool, optional
        Whether the law drives the heading to the goal's too; default True, False for
        ``"dfl"`` (the run then stops and "time to goal" counts on the position only).
    key, title : str
        Registry-style key and one-line title (shown in results and provenance).

    Returns
    -------
    Law
        A law :func:`pputils.simulate` accepts.

    Raises
    ------
    ValueError
        An unknown family; a ``control``, ``lyapunov``, ``vdot_claim``, ``bounds`` or
        ``checks`` that is not a function or does not take the family's arguments; ``params``
        that is not a dict of names to finite real numbers; ``bounds`` whose output at t = 0
        is not a dict of the family's coordinates to (lower, upper) with lower < upper, or
        that raises.

    Examples
    --------
    >>> def my_law(t, r, gamma, delta, p):
    ...     return p["k"] * r * math.cos(gamma), 2.0 * gamma
    >>> law = custom_law(my_law, params={"k": 1.0})
    """
    if family not in ("polar", "tv", "dfl"):
        raise ValueError(f"family must be 'polar', 'tv' or 'dfl', got {family!r}")
    if not isinstance(key, str):
        raise ValueError(f"key must be a string, got {key!r}")
    if not callable(control):
        raise ValueError(f"control must be a function, got {control!r}")
    for name, fn in (("lyapunov", lyapunov), ("vdot_claim", vdot_claim), ("bounds", bounds), ("checks", checks)):
        if fn is not None and not callable(fn):
            raise ValueError(f"{name} must be a function or None, got {_short(fn)} ({_a(fn)})")
    args, returns, v_args, claim_args = _SIGNATURES[family]
    _check_signature(control, "control", args, key, family, f" -> {returns}")
    for name, fn, fn_args in (("lyapunov", lyapunov, v_args), ("vdot_claim", vdot_claim, claim_args)):
        if fn is not None:
            _check_signature(fn, name, fn_args, key, family)
    if bounds is not None:
        _check_signature(bounds, "bounds", ("t", "p"), key, family, " -> {coordinate: (lower, upper)}")
    if checks is not None:
        _check_signature(checks, "checks", ("p",), key, family)
    if params is not None and not isinstance(params, Mapping):
        raise ValueError(f"params must be a dict of parameter names to numbers ({{'k1': 1.0}}), got {_short(params)} "
                         f"({_a(params)})")
    params = _args.params(params or {}, "(custom_law)")
    t_final = _args.positive(t_final, "t_final")

    def zero(*args):
        return 0.0 * args[1]
    base = dict(params or {})
    hint = " (declare each name in custom_law(params={...}))"
    if family == "polar":
        refs, defaults = ("none",), {"none": base}
    elif family == "dfl":
        refs, defaults = ("none",), {"none": {"xi0": _xi0_default, **base}}
    else:
        refs = ("heating", "oscillator")
        defaults = {"heating": {**_HEATING, **base}, "oscillator": {**_oscillator(0.4, 2.0), **base}}

    def check(p):
        if family == "dfl" and not (math.isfinite(p["xi0"]) and p["xi0"] != 0):
            raise ValueError(f"xi0 = {p['xi0']!r} must be finite and non-zero: omega divides by xi = v (section 2.3)")
        if checks is not None:
            try:
                checks(Params(p, key, hint))
            except ValueError:
                raise
            except Exception as exc:  # noqa: BLE001 (a bug in the student's checks)
                raise ValueError(f"custom law {key}: checks(p) raised {type(exc).__name__}: {exc} (it must return "
                                 "None, or raise ValueError for a parameter out of range)") from exc

    def as_params(p):
        return p if isinstance(p, Params) and p.hint else Params(p, key, hint)

    def with_params(fn):
        if fn is None:
            return None

        def call(*args):
            return fn(*args[:-1], as_params(args[-1]))
        call.__doc__ = fn.__doc__
        return _pointwise(call)

    from .simulation import FAMILIES  # noqa: PLC0415 (simulation imports this module)
    # the coordinates every simulator computes (the robot model's controller of a "tv" law has e1, e2, e3 only)
    coordinates = tuple(c for c in FAMILIES[family].coordinates if not (family == "tv" and c in ("xd", "vd")))
    law = Law(key, title, family, _custom_control(control, key, family, as_params), with_params(lyapunov) or zero,
              with_params(vdot_claim) or zero, {"law": "yours"}, defaults, {r: float(t_final) for r in refs},
              bounds=None if bounds is None else _custom_bounds(bounds, key, coordinates, as_params),
              checks=check, references=refs,
              regulates_heading=(family != "dfl") if regulates_heading is None else bool(regulates_heading))
    if bounds is not None:  # the bounds' output, checked once at t = 0 with the default parameters
        p0 = Params({info.name: info.value for info in law.parameters()}, key, hint)
        _bounds_output(law.bounds(0.0, p0), key, coordinates, at_start=True, shape=())
    return law


def parameter_table(fmt: str = "markdown") -> str:
    """A table of every law's parameters and their defaults, generated from :data:`pputils.LAWS`.

    One row per (law, reference generator): the default value of each parameter, as
    :func:`pputils.simulate` uses it when the parameter is left out. A default that
    depends on the initial pose is shown as "from q0" (e.g. rho0_r = 2 r0 of (3.16)).

    Parameters
    ----------
    fmt : {"markdown", "html"}
        Output format (the API page of the book shows the HTML one).

    Returns
    -------
    str
        The table.

    Examples
    --------
    >>> print(parameter_table().splitlines()[0])
    | law | what it does | reference | parameters (defaults) |
    """
    import html

    if fmt not in ("markdown", "html"):
        raise ValueError(f"fmt must be 'markdown' or 'html', got {fmt!r}")
    head = ("law", "what it does", "reference", "parameters (defaults)")
    rows = []
    for key, law in LAWS.items():
        for reference, defaults in law.defaults.items():
            cells = [(name, "from q0" if callable(value) else f"{float(value):.6g}") for name, value in defaults.items()]
            rows.append((key, law.title, reference, cells))
    if fmt == "markdown":
        lines = ["| " + " | ".join(head) + " |", "|---|---|---|---|"]
        lines += [f"| {k} | {t} | {r} | " + ", ".join(f"`{n}` = {v}" for n, v in c) + " |" for k, t, r, c in rows]
        return "\n".join(lines)
    esc = html.escape
    lines = ['<table class="table pputils-parameters">', "<thead><tr>" + "".join(f"<th>{h}</th>" for h in head)
             + "</tr></thead>", "<tbody>"]
    for k, t, r, c in rows:
        params = ", ".join(f"<code>{esc(n)}</code> = {esc(v)}" for n, v in c)
        lines.append(f"<tr><td>{esc(k)}</td><td>{esc(t)}</td><td>{esc(r)}</td><td>{params}</td></tr>")
    lines += ["</tbody>", "</table>"]
    return "\n".join(lines)
