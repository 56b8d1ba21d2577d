"""What a law says about itself: each parameter's value, meaning and equation, and ``help(law)``.

:class:`pputils.registry.Law` calls these when asked (``law.parameters(q0)``, ``help(law)``);
no simulation needs them.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass

from . import checks
from .families import FAMILIES, initial_coordinates


@dataclass(frozen=True)
class ParamInfo:
    """One parameter of a law: its value for a start, its default, meaning and equation."""

    name: str
    value: float
    default: str
    meaning: str
    equation: str
    from_start: bool = False

    def __str__(self) -> str:
        dep = f"  [default {self.default}]" if self.from_start else ""
        return f"{self.name} = {self.value:.7g}: {self.meaning} {self.equation}{dep}"


def parameters(law, q0=(-1.0, -1.0, 0.0), reference: str | None = None, goal=(0.0, 0.0, 0.0)) -> list[ParamInfo]:
    """Each parameter of ``law`` with its default resolved for the start ``q0``, its meaning and equation.

    Parameters
    ----------
    law : Law
        The law.
    q0, goal : (x, y, theta)
        Start and goal pose in the world frame (m, m, rad).
    reference : {"heating", "oscillator"}, optional
        The generator of a chapter-4 law (default heating).
    """
    ref = law.reference(reference)
    c0 = initial_coordinates(checks.pose(q0, "q0"), checks.pose(goal, "goal"))
    p = law.resolve(c0, {}, ref)
    out = []
    for name, default in law.defaults[ref or "none"].items():
        meaning, eq = meaning_of(law, name, ref or "none")
        text = repr(default) if callable(default) else f"{float(default):g}"
        out.append(ParamInfo(name, p[name], text, meaning, eq, callable(default)))
    return out


def parameter_table(law, q0=(-1.0, -1.0, 0.0), reference: str | None = None, goal=(0.0, 0.0, 0.0)) -> str:
    """:func:`parameters` as text, a heading line and one line each (same arguments)."""
    ref = law.reference(reference)
    q = ", ".join(f"{float(v):g}" for v in q0)
    head = f"law {law.key}{' with ' + ref if ref else ''}: parameters for q0 = ({q})"
    return "\n".join([head, *(f"  {p}" for p in parameters(law, q0, reference, goal))])


def describe(law) -> str:
    """What ``help(law)`` shows: title, family signature, equations, parameters, notes."""
    fam = FAMILIES[law.family]
    eqs = ", ".join(f"{k} {v}" for k, v in law.equations.items())
    lines = [f"Law {law.key}: {law.title}", "",
             f"family {law.family!r}: control({', '.join(fam.args)}) -> {fam.returns}"
             + (", applied as v = vd cos e3 - u1, omega = -u2 (4.1)" if law.family == "tv" else ""),
             f"equations: {eqs}", f"bounded coordinates: {', '.join(law.bounded_coordinates()) or 'none'}",
             f"references: {', '.join(law.references)}"]
    if not law.claim_holds:
        lines.append("the claimed V' does not hold for the law as printed (see note)")
    if law.note:
        lines.append(f"note: {law.note}")
    for ref in law.defaults:
        lines += ["", parameter_table(law, reference=None if ref == "none" else ref)]
    lines += ["", "Simulate with pputils.simulate(law, q0, **parameters); "
              "law.parameters(q0) gives the defaults for another start."]
    doc = getattr(law.control, "__doc__", None)
    if doc:
        lines += ["", "The control function:", "", *("    " + ln for ln in inspect.cleandoc(doc).splitlines())]
    return "\n".join(lines)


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
_RHO = {"rho0": "initial value rho(0) of the performance function", "rho_inf": "limit of rho(t) as t grows",
        "l": "decay rate of rho(t) = (rho0 - rho_inf) exp(-l t) + rho_inf"}


def meaning_of(law, name: str, reference: str) -> tuple[str, str]:
    """(meaning, equation) of parameter ``name`` of ``law``."""
    own = law.equations.get("law", "")
    if own == "yours":
        return "a parameter of your law", "(yours)"
    if name in _GAINS.get(law.family, {}):
        return _GAINS[law.family][name], own
    if name in ("kd1", "kd2"):
        return f"derivative gain on {'xy'[int(name[-1]) - 1]}", own
    if name == "xd0":
        return "initial position x_d(0) of the reference", "(4.4)" if reference == "heating" else "(4.9)"
    base, suffix = (name[:-2], name[-2:]) if name[-2:] in ("_r", "_g") else (name, "")
    bound = {"_r": "(2.2)", "_g": "(3.15)"}.get(suffix) or law.equations.get("bound", "(2.2)").split(",")[0]
    if base in _RHO:
        return _RHO[base] + _OF[suffix], "(4.22)" if law.family == "tv" else bound
    if base == "M":
        return _MEANINGS["M"][0] + _OF[suffix], "(2.2)"
    meaning, eq = _MEANINGS.get(name, ("parameter of the law", None))
    return meaning, eq or own
