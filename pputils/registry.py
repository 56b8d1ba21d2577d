"""The registry of laws: :class:`~pputils.registry.Law` (one record holds every fact about a law), ``LAWS``, lookups.

:mod:`pputils.laws` fills ``LAWS`` with one ``register`` call per law of the thesis.

Glossary of the recurring parameter names (the thesis' symbols; a suffix ``_r`` or ``_g`` names the
bound on r or on gamma):

* ``rho0, rho_inf, l`` -- the performance function rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf (2.2),
  with rho0 > rho_inf > 0, l > 0;
* ``M`` -- the bound on the side opposite to e(0) is -M rho(t) (2.2), 0 < M <= 1;
* ``k1, k2, k3`` -- the gains of each law (``k2bar`` the lateral gain of (4.2));
* ``rho_bar`` -- the constant bound ``|e3| < (pi/2) rho_bar`` of (4.19), 0 < rho_bar <= 1;
* ``k4, k5`` (heating function (4.4)), ``kd, kn2, xd0, vd0`` (oscillator (4.8)-(4.9));
* ``xi0`` -- the start of the DFL integrator xi = v (section 2.3), non-zero.

Parameters
----------
law, key : str or Law
    A key of ``LAWS`` (the thesis' equation number as a string, ``"4.20"``) or a :class:`~pputils.registry.Law`.
reference : {"heating", "oscillator"}, optional
    The generator of a chapter-4 law (default its first, heating); None for the other laws.
q0, goal : (x, y, theta), optional
    Start and goal pose in the world frame (m, m, rad); default (-1, -1, 0) and the origin.
params, given : mapping of str to float
    Parameters given by name (the others take their defaults).
c0 : dict
    The start's coordinates in the goal frame (:func:`pputils.families.initial_coordinates`).
bounded : bool
    Keep only the laws that guarantee a bound.

Examples
--------
>>> import pputils
>>> law = pputils.LAWS["3.16c"]
>>> law.family, law.bounded_coordinates()
('polar', ('r', 'gamma'))
>>> [str(p) for p in law.parameters((-1, -1, 0)) if p.name == "rho0_r"]
['rho0_r = 2.828427: initial value rho(0) of the performance function (bound on r) (2.2)  [default 2 r(0)]']
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

from . import checks
from .families import FAMILIES, initial_coordinates

__all__ = ["Law", "LAWS", "get_law", "law_and_reference", "register", "cases", "polar_laws", "bounded_cases",
           "bounded_laws", "turtlesim_laws"]


class Params(dict):
    """The parameters ``p`` a law's functions receive: a dict whose missing key is a clear ``ValueError``."""

    def __init__(self, values=(), law: str = "?", hint: str = ""):
        super().__init__(values)
        self.law, self.hint = law, hint

    def __missing__(self, name):
        known = ", ".join(k for k in self if k not in ("sx", "sy")) or "none"
        raise ValueError(f"law {self.law}: parameter {name!r} is not set; the law's parameters are: {known}"
                             f"{self.hint}")


class FromStart:
    """A default computed from the start: ``fn(c0)`` of the initial coordinates in the goal frame
    (``r``, ``gamma``, ``delta``, ``xg``, ``yg``, ``thg``, ...), e.g. rho0_r = 2 r(0); ``text`` reads it."""

    def __init__(self, fn: Callable, text: str):
        self.fn, self.text = fn, text

    def __call__(self, c0, p=None):
        return self.fn(c0)

    def __repr__(self) -> str:
        return self.text


class Derived(FromStart):
    """A default computed from parameters listed before it: ``fn(p)``, e.g. kd = 0.2 rho_bar (Fig 4.10)."""

    def __call__(self, c0, p=None):
        return self.fn(p)


@dataclass(frozen=True)
class Law:
    """A control law and what the thesis claims about it.

    Attributes
    ----------
    key : str
        The thesis' equation number (``"3.16"``); a ``c`` suffix marks our correction.
    title : str
        One line saying what the law does.
    family : {"polar", "tv", "dfl"}
        The coordinates its functions take (:data:`pputils.families.FAMILIES`).
    control, lyapunov, vdot_claim : callable
        The law, its Lyapunov function V and the derivative the thesis claims for V.
    equations : dict
        Thesis equation numbers of the law, V, the claim and the bound.
    defaults : mapping
        Per reference (``"none"``, ``"heating"``, ``"oscillator"``) the default parameters; a value
        may be a ``FromStart`` (of the start) or a ``Derived`` (of earlier parameters).
    t_final : mapping
        Default simulated time per reference (s).
    bounds : callable or None
        ``bounds(t, p) -> {coordinate: (lower, upper)}``: the bounds the law guarantees.
    checks : callable or None
        ``checks(p)`` raises ``ValueError`` for a parameter outside its range.
    claim_holds : bool
        Whether the law as written gives exactly the claimed V' (the symbolic check tests it).
    note : str
        What we found; for a ``c`` law what was changed and why.
    regulates_heading : bool
        False for the DFL laws, which steer the position only.
    references : tuple of str
        The reference generators the law runs with (``("none",)`` for chapters 2-3).
    integrator : mapping
        Per reference, ``(method, rtol, error)`` for ``simulate`` (atol = rtol/100): the fastest candidate
        within 3e-7 of a DOP853 rtol 1e-12 reference at q0 = (-1, -1, 0) (``python -m bench.run``).
    gain_ranges : mapping
        Per reference, the Monte Carlo boxes ``name -> (low, high, "log" | "lin")``; required with bounds.
    turtlesim_t_final : float or None
        Simulated time of the law's chapter-5 turtlesim figures (ours); None if chapter 5 does not run it.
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

    def __repr__(self) -> str:  # short and stable in notebook output
        return f"Law({self.key!r}: {self.title})"


    def reference(self, reference: str | None) -> str | None:
        """The reference a run uses: the law's first when None; None for a law without one."""
        if self.references == ("none",):
            if reference is not None and reference != "none":
                raise ValueError(f"law {self.key} takes no reference generator (only the chapter-4 laws do), "
                                 f"got {reference!r}")
            return None
        reference = self.references[0] if reference is None else reference
        if not isinstance(reference, str) or reference not in self.references:
            raise ValueError(f"reference must be 'heating' (4.4) or 'oscillator' (4.8)-(4.9), got {reference!r}")
        return reference

    def resolve(self, c0: dict, given: Mapping[str, float], reference: str | None) -> Params:
        """The parameters of a run: ``given`` over the defaults, each default resolved in order."""
        p = Params(law=self.key)
        for name, default in self.defaults[reference or "none"].items():
            value = given[name] if name in given else default
            p[name] = float(value(c0, p) if callable(value) else value)
        return p

    def parameters(self, q0=(-1.0, -1.0, 0.0), reference: str | None = None, goal=(0.0, 0.0, 0.0)) -> list:
        """Each parameter with its default resolved for the start ``q0``, its meaning and equation."""
        from .describe import parameters
        return parameters(self, q0, reference, goal)

    def parameter_table(self, q0=(-1.0, -1.0, 0.0), reference: str | None = None, goal=(0.0, 0.0, 0.0)) -> str:
        """:meth:`parameters` as text (what ``python -m pputils params`` prints)."""
        from .describe import parameter_table
        return parameter_table(self, q0, reference, goal)

    def bounded_coordinates(self) -> tuple[str, ...]:
        """The coordinates the law keeps inside bounds (``("r", "gamma")`` for 3.16)."""
        if self.bounds is None:
            return ()
        c0 = initial_coordinates((-1.0, -1.0, 0.0), (0.0, 0.0, 0.0))
        ref = self.reference(None)
        p = self.resolve(c0, {}, ref)
        FAMILIES[self.family].start(p, c0, {})
        return tuple(self.bounds(0.0, p))

    def describe(self) -> str:
        """What ``help(law)`` shows: title, family signature, equations, parameters, notes."""
        from .describe import describe
        return describe(self)


class _LawDoc:
    """``Law.__doc__`` is the class docstring; ``law.__doc__`` is that law's :meth:`Law.describe`."""

    def __init__(self, doc: str):
        self.doc = doc

    def __get__(self, obj, cls=None):
        return self.doc if obj is None else obj.describe()


Law.__doc__ = _LawDoc(Law.__doc__)

#: Every law of the thesis by key (filled by :mod:`pputils.laws`).
LAWS: dict[str, Law] = {}


def register(law: Law) -> Law:
    """Add ``law`` to :data:`~pputils.LAWS` under its key."""
    LAWS[law.key] = law
    return law


def get_law(key: "str | Law") -> Law:
    """The law of a key (a :class:`~pputils.registry.Law` is returned as it is); ``ValueError`` lists the known keys.

    Examples
    --------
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
    if key not in LAWS:
        raise ValueError(f"unknown law key {key!r}; known keys: {', '.join(LAWS)}")
    return LAWS[key]


def law_and_reference(law: "str | Law", reference: str | None = None, params=()) -> tuple[Law, str | None]:
    """The law of a key and the reference a run of it uses; ``ValueError`` for an unknown law,
    a reference it does not take, or a parameter name (of ``params``) it does not have."""
    law = get_law(law)
    reference = law.reference(reference)
    defaults = law.defaults[reference or "none"]
    unknown = sorted(set(params) - set(defaults), key=str)
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(map(str, unknown))} for law {law.key}"
                         f"{' with ' + reference if reference else ''}; known: {', '.join(defaults)}")
    return law, reference


# ----------------------------------------------------------------------------- derived sets

def cases() -> list[tuple[str, str | None]]:
    """Every (law, reference) pair of the registry, reference None for the laws without a generator."""
    return [(k, None if r == "none" else r) for k, law in LAWS.items() for r in law.references]


def polar_laws() -> tuple[str, ...]:
    """Keys of the chapter-3 laws (family ``"polar"``)."""
    return tuple(k for k, law in LAWS.items() if law.family == "polar")


def bounded_cases() -> tuple[tuple[str, str | None], ...]:
    """(law, reference) pairs whose law guarantees a bound: the Monte Carlo certification set."""
    return tuple((k, r) for k, r in cases() if LAWS[k].bounds is not None)


def bounded_laws() -> tuple[str, ...]:
    """Keys of the laws that guarantee a bound."""
    return tuple(k for k, law in LAWS.items() if law.bounds is not None)


def turtlesim_laws(bounded: bool = False) -> tuple[str, ...]:
    """Keys of the laws chapter 5 runs on turtlesim (``turtlesim_t_final`` set); only bounded ones if asked."""
    return tuple(k for k, law in LAWS.items()
                 if law.turtlesim_t_final is not None and (law.bounds is not None or not bounded))
