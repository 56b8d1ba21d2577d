"""A law of your own: :func:`custom_law` wraps your functions as a :class:`~pputils.registry.Law`.

The law is checked once, when it is built: each function's signature against its family's, and
one call of ``control`` (and of ``bounds``) at the thesis' start (-1, -1, 0) with the default
parameters. During a run your functions are called as they are: an exception they raise
propagates with its own traceback, with a note saying where (time and coordinates).
"""
from __future__ import annotations

import inspect
import math
from types import SimpleNamespace
from typing import Callable, Mapping

import numpy as np

from . import checks as validate
from .families import FAMILIES, initial_coordinates
from .laws import XI0_DEFAULT, heating_defaults, oscillator_defaults
from .registry import Law, Params

__all__ = ["custom_law"]

_HINT = " (declare each name in custom_law(params={...}))"


def _stack(results: list, shape: tuple):
    """The results of a call per point as arrays; a point that raised an ArithmeticError (None) is nan there."""
    first = next((r for r in results if r is not None), (math.nan, math.nan))
    nan = {k: (math.nan, math.nan) for k in first} if isinstance(first, Mapping) else \
        tuple(math.nan for _ in first) if isinstance(first, tuple) else math.nan
    results = [nan if r is None else r for r in results]
    if isinstance(first, Mapping):
        return {k: tuple(np.array([float(r[k][i]) for r in results]).reshape(shape) for i in (0, 1)) for k in first}
    if isinstance(first, tuple):
        return tuple(np.array([float(r[i]) for r in results]).reshape(shape) for i in range(len(first)))
    return np.array([float(r) for r in results]).reshape(shape)


def _fits(out, shape: tuple) -> bool:
    items = [v for pair in out.values() for v in pair] if isinstance(out, Mapping) else \
        (out if isinstance(out, tuple) else (out,))
    try:
        for o in items:
            np.broadcast_to(np.asarray(o, dtype=float), shape)
        return True
    except (TypeError, ValueError):
        return False


def pointwise(fn: Callable) -> Callable:
    """``fn(t, *coords, p)`` (or ``bounds(t, p)``) that also takes arrays: if ``fn`` fails on them
    (``math.cos``, ``if gamma > 0:``), it is called once per point and the results are stacked.

    An exception raised at a point propagates as it is, with a note naming the point; on arrays, an
    ArithmeticError (division by zero, overflow) gives nan at that point, as numpy would.
    ``wrapper.per_point()`` says whether the last call on arrays went point by point.
    """
    state = {"arrays": True}

    def at(v, i, shape):
        return np.broadcast_to(v, shape)[i].item() if isinstance(v, np.ndarray) and v.ndim > 0 else v

    def call(t, args):
        try:
            return fn(t, *args)
        except Exception as exc:
            coords = ", ".join(f"{float(c):.6g}" for c in args[:-1])
            exc.add_note(f"raised by {getattr(fn, '__name__', 'the function')} at t = {float(t):.6g}"
                         + (f", coordinates ({coords})" if coords else ""))
            raise

    def wrapper(t, *args):
        p = args[-1]
        shape = np.broadcast_shapes(*(np.shape(v) for v in (t, *args[:-1], *p.values())
                                      if isinstance(v, np.ndarray) and v.ndim > 0))
        if not shape:
            return call(t, args)
        try:  # arrays first at every call, so that a run does not depend on the runs before it
            with np.errstate(all="ignore"):
                out = fn(t, *args)
            state["arrays"] = _fits(out, shape)
        except Exception:  # noqa: BLE001 (a float-only function fails in many ways on arrays)
            state["arrays"] = False
        if state["arrays"]:
            return out

        def point(i):
            q = {k: at(v, i, shape) for k, v in p.items()}
            try:
                return call(at(t, i, shape), (*(at(c, i, shape) for c in args[:-1]),
                                              Params(q, p.law, p.hint) if isinstance(p, Params) else q))
            except ArithmeticError:  # plain-float math where numpy gives inf or nan: nan at that point
                return None
        return _stack([point(i) for i in np.ndindex(shape)], shape)

    wrapper.per_point = lambda: not state["arrays"]
    wrapper.__doc__, wrapper.__wrapped__ = fn.__doc__, fn
    return wrapper


def _signature(fn, role: str, args: tuple, key: str, family: str, returns: str = "") -> None:
    """``ValueError`` unless ``fn`` is a function accepting the family's positional arguments."""
    if not callable(fn):
        raise ValueError(f"{role} must be a function{'' if role == 'control' else ' or None'}, got {fn!r:.80} "
                         f"({validate.article(fn)})")
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # a builtin without a signature: nothing to check
        return
    try:
        sig.bind(*args)
    except TypeError as exc:
        name = getattr(fn, "__name__", type(fn).__name__)
        raise ValueError(f"custom law {key}: {role} of family {family!r} must take {len(args)} arguments "
                         f"{role}({', '.join(args)}){returns}, but {name}{sig} does not: {exc}") from None


def _zero(t, *args):
    """V = V' = 0 when you give none."""
    return 0.0 * args[0]


def _real(value, finite: bool = True) -> bool:
    """A real number that fits a float (or a one-element real array); ``finite``: and is finite."""
    if isinstance(value, np.ndarray):
        return value.size == 1 and value.dtype.kind in "iuf"
    try:
        return validate.is_real(value) and (not finite or bool(np.isfinite(float(value))))
    except OverflowError:  # an int beyond the float range
        return False


def _first_call(law: Law, coordinates: tuple) -> None:
    """Call ``control`` (and ``bounds``) once at the start (-1, -1, 0) and check what comes back."""
    c0 = initial_coordinates((-1.0, -1.0, 0.0), (0.0, 0.0, 0.0))
    reference = law.reference(None)
    p = law.resolve(c0, {}, reference)
    fam = FAMILIES[law.family]
    fam.start(p, c0, {})
    seen = []

    def probe(t, *args):  # the family computes the coordinates at the start and hands them over here
        seen.extend(args)
        return 0.0, 0.0
    y0 = [c0["xg"], c0["yg"], c0["thg"], *fam.aux0(p, reference)]
    fam.evaluate(SimpleNamespace(law=SimpleNamespace(control=probe), p=p, reference=reference), 0.0, y0, True)
    out = law.control(0.0, *seen)
    if not (isinstance(out, (tuple, list, np.ndarray)) and len(out) == 2 and all(map(_real, out))):
        raise ValueError(f"custom law {law.key}: the control function returned {out!r:.80} at the start (-1, -1, 0); "
                         f"it must return {fam.returns}: two real numbers")
    if law.bounds is None:
        return
    out = law.bounds(0.0, p)
    head = f"custom law {law.key}: bounds(t, p) must return a dict {{coordinate: (lower, upper)}}"
    if not isinstance(out, Mapping):
        raise ValueError(f"{head}, but it returned {out!r:.80}")
    for name, pair in out.items():
        if name not in coordinates:
            raise ValueError(f"{head}, with coordinates among {', '.join(coordinates)}; got {name!r}")
        if not (isinstance(pair, (tuple, list)) and len(pair) == 2 and all(_real(v, False) for v in pair)
                and pair[0] < pair[1]):
            raise ValueError(f"{head} with real numbers lower < upper; at t = 0 the bound on {name} is {pair!r:.80}")


def custom_law(control: Callable, *, family: str = "polar", params: Mapping[str, float] | None = None,
               lyapunov: Callable | None = None, vdot_claim: Callable | None = None,
               bounds: Callable | None = None, t_final: float = 15.0, key: str = "custom",
               title: str = "a law of your own", checks: Callable | None = None,
               regulates_heading: bool | None = None) -> Law:
    """Wrap your own control function as a :class:`~pputils.registry.Law` that every simulator runs.

    Parameters
    ----------
    control : callable
        ``control(t, <coordinates>, p)`` with the family's coordinates (:mod:`pputils.families`): polar
        ``(r, gamma, delta) -> (v, omega)``; tv ``(e1, e2, e3, vd) -> (u1, u2)`` applied by (4.1), run with
        ``reference="heating"`` or ``"oscillator"``, whose parameters join yours; dfl ``(ex, ey, dex, dey)
        -> (x'', y'')``, with the parameter ``xi0`` (not 0). ``p`` holds your ``params``. numpy, or plain
        ``math`` and ``if`` (then it is called once per point).
    family : {"polar", "tv", "dfl"}
        Which coordinates the functions take.
    params : dict of str to float, optional
        Parameter names and defaults; ``simulate(law, q0, name=value)`` overrides a declared name.
    lyapunov, vdot_claim : callable, optional
        Your V and claimed V' (the control's arguments; V without ``vd``); default 0.
    bounds : callable, optional
        ``bounds(t, p) -> {coordinate: (lower, upper)}``: the start must lie strictly inside; a crossing
        stops the run with :class:`~pputils.BoundViolation`.
    t_final : float
        Default simulated time (s).
    key, title : str
        Registry-style key and one-line title.
    checks : callable, optional
        ``checks(p)`` raising ``ValueError`` for a parameter out of range.
    regulates_heading : bool, optional
        Whether the law also drives the heading; default True, False for ``"dfl"``.

    Returns
    -------
    Law
        A law that :func:`pputils.simulate`, the batch and the robot model accept.

    Examples
    --------
    >>> import math, pputils
    >>> def aicardi(t, r, gamma, delta, p):  # (3.3) with plain math
    ...     s = math.sin(gamma) * math.cos(gamma) / gamma if gamma else 1.0
    ...     return p["k1"] * r * math.cos(gamma), p["k2"] * gamma + p["k1"] * s * (gamma + p["k3"] * delta)
    >>> law = pputils.custom_law(aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0})
    >>> pputils.simulate(law, (-1, -1, 0), k2=4.0).status
    'goal'
    >>> pputils.custom_law(lambda t, r, gamma, p: (r, gamma))
    Traceback (most recent call last):
        ...
    ValueError: custom law custom: control of family 'polar' must take 5 arguments control(t, r, gamma, delta, p) -> (v, omega), but <lambda>(t, r, gamma, p) does not: too many positional arguments
    """
    if family not in FAMILIES:
        raise ValueError(f"family must be 'polar', 'tv' or 'dfl', got {family!r}")
    if not isinstance(key, str):
        raise ValueError(f"key must be a string, got {key!r}")
    fam = FAMILIES[family]
    for role, fn, args in (("control", control, fam.args), ("lyapunov", lyapunov, ("t", *fam.lyapunov_args, "p")),
                           ("vdot_claim", vdot_claim, ("t", *fam.claim_args, "p")), ("bounds", bounds, ("t", "p")),
                           ("checks", checks, ("p",))):
        if fn is not None or role == "control":
            _signature(fn, role, args, key, family, f" -> {fam.returns}" if role == "control" else "")
    if params is not None and not isinstance(params, Mapping):
        raise ValueError(f"params must be a dict of parameter names to numbers ({{'k1': 1.0}}), got {params!r:.80} "
                         f"({validate.article(params)})")
    base = validate.params({} if params is None else params, "(custom_law)")
    t_final = validate.positive(t_final, "t_final")
    defaults = {"polar": {"none": base}, "dfl": {"none": {"xi0": XI0_DEFAULT, **base}},
                "tv": {"heating": {**heating_defaults(), **base},
                       "oscillator": {**oscillator_defaults(0.4, 2.0), **base}}}[family]

    def with_params(fn, pair=False):  # your function sees p as a Params that names your law in a missing-key error
        def call(*args):
            p = args[-1]
            out = fn(*args[:-1], p if isinstance(p, Params) and p.hint else Params(p, key, _HINT))
            return tuple(out) if pair and isinstance(out, (list, np.ndarray)) and len(out) == 2 else out
        call.__name__, call.__doc__, call.__wrapped__ = getattr(fn, "__name__", "your function"), fn.__doc__, fn
        return pointwise(call)

    law = Law(key, title, family, with_params(control, pair=True), with_params(lyapunov) if lyapunov else _zero,
              with_params(vdot_claim) if vdot_claim else _zero, {"law": "yours"}, defaults,
              {r: t_final for r in defaults}, bounds=with_params(bounds) if bounds else None,
              checks=(lambda p: checks(Params(p, key, _HINT))) if checks else None, references=tuple(defaults),
              regulates_heading=(family != "dfl") if regulates_heading is None else bool(regulates_heading))
    # the coordinates every simulator computes (the robot model's controller of a "tv" law has e1, e2, e3 only)
    _first_call(law, tuple(c for c in fam.coordinates if not (family == "tv" and c in ("xd", "vd"))))
    return law
