"""Check your own law: the book's three verifications applied to any law, in one call.

:func:`check` takes a registry key (``"3.16"``) or a law of :func:`pputils.custom.custom_law` and runs

Lyapunov claim
    A thesis law: its claim checked by ``symbolic.lyapunov_check``, the appendix's own check
    (its transcription, sample and verdict), with the residual compared against the errata's
    (:func:`.symbolic.residual_matches`). Your law, when you gave ``lyapunov=``: V' = dV/dt + grad V . f
    along the closed loop of your family (the rates :mod:`.symbolic` derives from (2.1)). *Symbolically*
    when your functions can be traced with sympy (they use ``math`` or ``numpy`` functions that sympy
    has: ``sin``, ``cos``, ``tan``, ``exp``, ``log``, ``sqrt``, ``arctan2``...; no ``if`` on a
    coordinate), then V' - claim is decided by the symbolic layer's simplification; otherwise
    *numerically*, by a central difference of V along the flow (:data:`H`). Either way V' and the claim are
    evaluated on ``n_states`` seeded states of the law's domain (inside your ``bounds``), where V' <= 0
    and V' = claim (when you gave ``vdot_claim=``) must hold; the worst state is the counterexample.
Bounds and convergence
    ``n_starts`` seeded feasible starts of :func:`.montecarlo.sample_poses` (its sampler, seed and draw
    budget), integrated at once by :func:`.montecarlo.run_batch`: the starts whose run crossed a bound,
    and the book's time to goal (settling of the pose error below
    :data:`pputils.figures.measures.GOAL_TOL`) and final error; a start that does not settle within the
    law's horizon is reported.
"""
from __future__ import annotations

import inspect
import json
import math
import types
from dataclasses import asdict, dataclass

import numpy as np
import sympy as sp

from .. import checks, custom
from ..families import FAMILIES, initial_coordinates
from ..registry import LAWS, get_law
from ..simulation import SimulationError
from . import montecarlo as mc
from .batch import BatchResult, simulate_batch
from . import symbolic as sym

__all__ = ["check", "CheckReport", "N_STATES", "N_STARTS", "WORK"]

#: default number of sampled states of the Lyapunov check of your law (the thesis laws use the appendix's sample)
N_STATES = 2000
#: default number of sampled starts of the bounds and convergence checks (``bench/run.py`` measures the time)
N_STARTS = 200
#: a state where V' - claim exceeds this times (1 + |V'| + |claim|) (or V' exceeds it times (1 + |V'|)) is a
#: violation: the symbolic layer's REL_TOL for a traced V', a looser one for a central difference
TOL = {"symbolic": sym.REL_TOL, "numerical": 1e-5}
#: longest V' - claim (sympy operations) that sympy is asked to reduce to 0; a longer one is compared on the states
MAX_OPS = 200
#: length of the central difference along the flow: time step H / (1 + sum |rate| / room to the bound) (s)
H = 1e-4
#: default work budget of the batch of starts (pose-steps, see :mod:`.batch`): a sixth of the Monte Carlo page's,
#: so that a stiff law ends the check within seconds; the starts still running then count as not settled
WORK = 500_000
#: starts listed per failing kind in the report
N_LISTED = 5

_SYMBOLS = {"t": sym.t, "r": sym.r, "gamma": sym.g, "delta": sym.d, "e1": sym.e1, "e2": sym.e2, "e3": sym.e3,
            "vd": sym.vd, "ex": sym.ex, "ey": sym.ey, "dex": sym.dex, "dey": sym.dey}
#: sampling ranges of each coordinate (t is drawn in (0, t_final)); a finite bound replaces them, within _HARD
_RANGES = {"r": (0.01, 3.0), "gamma": (-math.pi, math.pi), "delta": (-math.pi, math.pi), "e1": (-2.0, 2.0),
           "e2": (-2.0, 2.0), "e3": (-math.pi, math.pi), "vd": (-2.0, 2.0), "ex": (-2.0, 2.0), "ey": (-2.0, 2.0),
           "dex": (-2.0, 2.0), "dey": (-2.0, 2.0)}
_HARD = {"r": (0.0, np.inf), "gamma": (-math.pi, math.pi), "delta": (-math.pi, math.pi), "e3": (-math.pi, math.pi)}
_SYMPY = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "log": sp.log, "sqrt": sp.sqrt,
          "arctan2": sp.atan2, "atan2": sp.atan2, "arctan": sp.atan, "atan": sp.atan, "arcsin": sp.asin,
          "asin": sp.asin, "arccos": sp.acos, "acos": sp.acos, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
          "abs": sp.Abs, "fabs": sp.Abs, "absolute": sp.Abs, "sign": sp.sign, "pi": sp.pi, "e": sp.E,
          "hypot": lambda a, b: sp.sqrt(a**2 + b**2), "maximum": sp.Max, "minimum": sp.Min}


@dataclass(frozen=True)
class CheckReport:
    """What :func:`check` found: one dict per verification (None when it does not apply) and the verdict.

    ``str(report)`` is the short text for a notebook cell (one line when everything passes),
    :meth:`to_dict` / :meth:`to_json` the form of ``python -m pputils check``.
    """

    law: str
    lyapunov: dict | None
    bounds: dict | None
    convergence: dict
    passed: bool

    def to_dict(self) -> dict:
        """The report as a JSON-ready dict."""
        return asdict(self)

    def to_json(self) -> str:
        """The report as strict JSON (indented)."""
        return json.dumps(self.to_dict(), indent=2, allow_nan=False)

    def __str__(self) -> str:
        parts = [_text(k, getattr(self, k)) for k in ("lyapunov", "bounds", "convergence")]
        if self.passed:
            return f"law {self.law} passes: " + "; ".join(p[0] for p in parts if p)
        lines = [f"law {self.law} FAILS:"]
        for p in parts:
            if p:
                lines += [f"  {p[0]}", *(f"    {x}" for x in p[1:])]
        return "\n".join(lines)


def _fmt(x) -> str:
    return "none" if x is None else f"{x:.4g}" if isinstance(x, float) else str(x)


def _text(kind: str, d: dict | None) -> list[str]:
    """The report lines of one verification: a headline, then its counterexamples."""
    if d is None:
        return []
    if kind == "lyapunov":
        if "residual" in d:  # a thesis law
            head = (f"claim {d['claim']} {'holds' if d['holds'] else 'FAILS'} ({d['method']}, {d['states']:,} states)")
            if d["holds"]:
                return [head]
            return [head, f"V' - claim = {d['residual']} (the errata's residual: {d['errata_residual']})",
                    f"largest |V' - claim| {_fmt(d['largest_violation'])} at {d['counterexample']}"]
        what = "V' <= 0" + (" and V' = claim" if d["claim"] else "")
        how = d["method"] + ("; sympy did not reduce V' - claim to 0, the states decided"
                             if d["method"] == "symbolic" and d["holds"] and d["claim"] and not d["reduced_by_sympy"] else "")
        head = f"{what} {'holds' if d['holds'] else 'FAILS'} on {d['states']:,} sampled states ({how})"
        if d["holds"]:
            return [head]
        return [head, f"largest violation {_fmt(d['largest_violation'])} ({d['violated']}) at {d['counterexample']}"]
    if kind == "bounds":
        head = f"bounds {'held' if d['held'] else 'CROSSED'} on {d['starts']:,} starts"
        if d["held"]:
            return [head]
        return [head.replace("CROSSED on", f"CROSSED from {d['crossed']:,} of")] + \
            [f"start {c['q0']} crossed {', '.join(c['crossed'])}" for c in d["counterexamples"]]
    head = f"{d['settled']:,} of {d['starts']:,} starts settle within {d['horizon']:g} s" + \
        (f" (median {_fmt(d['median_settling_time'])} s, largest final error {_fmt(d['largest_final_error'])})"
         if d["settled"] else "")
    n = d["unfinished"]
    spent = [f"{n:,} run{'' if n == 1 else 's'} unfinished, budget spent: {d['budget_spent']}"] if d["budget_spent"] else []
    return [head] + spent + [f"start {c['q0']} does not settle (final error {_fmt(c['final_error'])})" for c in d["not_settled"]]


def check(law, *, n_states: int = N_STATES, n_starts: int = N_STARTS, seed: int = sym.SEED,
          reference: str | None = None, work: int = WORK) -> CheckReport:
    """The reviewer's verdicts on a law: its Lyapunov claim, its bounds and its convergence.

    Parameters
    ----------
    law : str or Law
        A registry key (``"3.16"``) or a law of :func:`pputils.custom.custom_law`.
    n_states : int
        Sampled states of the Lyapunov check of a custom law (a thesis law uses the appendix's
        1,000 points of ``symbolic.lyapunov_check``).
    n_starts : int
        Seeded feasible starts of the bounds and convergence checks, 1 to
        ``montecarlo.MAX_POSES``.
    seed : int
        Seed of the states and the starts, >= 0.
    reference : str, optional
        Reference generator of a ``"tv"`` law (``"heating"``, the default, or ``"oscillator"``).
    work : int
        Work budget of the batch of starts in pose-steps (``max_work`` of
        :func:`.batch.simulate_batch`); when it is spent, the starts still running count as not
        settled and the report quotes the batch's message.

    Returns
    -------
    CheckReport
        ``passed`` when V' <= 0 (and equals the claim) on every state, no start crosses a bound
        and every start settles within the law's horizon.

    Raises
    ------
    ValueError
        For an unknown law, a bad count or seed, or a reference the law does not take.

    Examples
    --------
    >>> import numpy as np, pputils
    >>> from pputils.verification.check import check
    >>> law = pputils.custom_law(lambda t, r, g, d, p: (r * np.cos(g), 3 * g + np.sin(g) * np.cos(g) / g * (g + 2 * d)),
    ...                          lyapunov=lambda t, r, g, d, p: (r**2 + g**2 + 2 * d**2) / 2)
    >>> print(check(law, n_states=200, n_starts=20))
    law custom passes: V' <= 0 holds on 200 sampled states (symbolic); 20 of 20 starts settle within 15 s ...
    """
    L, reference, _ = mc.check_arguments(law, reference, {})
    n_states = checks.count(n_states, "n_states", "sampled states", cap=mc.MAX_POSES)
    n_starts = checks.count(n_starts, "n_starts", "sampled starts", cap=mc.MAX_POSES)
    seed = checks.count(seed, "seed", "seed of the states and starts", zero=True)
    thesis = LAWS.get(L.key) is L
    lyap = _thesis_claim(L.key) if thesis else None if L.lyapunov is custom._zero else \
        _own_claim(L, reference, n_states, seed)
    bounds, conv = _runs(L, reference, n_starts, seed, checks.count(work, "work", "pose-steps of the batch"))
    passed = (lyap is None or lyap["holds"]) and (bounds is None or bounds["held"]) and \
        conv["settled"] == conv["starts"]
    return CheckReport(L.key, lyap, bounds, conv, bool(passed))


# ----------------------------------------------------------------------------- Lyapunov claim

def _thesis_claim(key: str) -> dict:
    """The appendix's verdict on a thesis law's claim."""
    c = sym.lyapunov_check(key)
    keep = {str(s) for s in c.residual.free_symbols} | {"t", "r", "gamma", "delta", "residual", "vdot", "claim"}
    ce = None if c.counterexample is None else {k: mc.rounded(v, 6) for k, v in c.counterexample.items() if k in keep}
    return {"method": c.decided_by, "states": c.n_points, "claim": c.equations["claim"], "holds": c.holds,
            "residual": str(c.residual), "errata_residual": bool(sym.residual_matches(key)),
            "largest_violation": mc.rounded(c.max_abs_residual, 6), "largest_vdot": mc.rounded(c.max_vdot, 6),
            "counterexample": ce}


def _setup(L, reference):
    """The family, the parameters (defaults resolved at the start (-1, -1, 0)) and the coordinate names."""
    fam = FAMILIES[L.family]
    c0 = initial_coordinates((-1.0, -1.0, 0.0), (0.0, 0.0, 0.0))
    p = L.resolve(c0, {}, reference)
    fam.start(p, c0, {})
    return fam, p, fam.args[1:-1]


def _states(L, p, names, reference, n: int, seed: int) -> dict:
    """``n`` seeded states: t in (0, t_final), each coordinate in its range or inside the law's bound (0.1 % off it)."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.0, L.t_final[reference or "none"], n)
    box = L.bounds(t, p) if L.bounds else {}
    out = {"t": t}
    for name in names:
        lo, hi = (np.full(n, v) for v in _RANGES[name])
        if name in box:  # a finite bound replaces the range (r > 0 and angles in [-pi, pi] still hold)
            b_lo, b_hi = (np.broadcast_to(np.asarray(v, float), (n,)) for v in box[name])
            hard = _HARD.get(name, (-np.inf, np.inf))
            lo = np.where(np.isfinite(b_lo), np.maximum(b_lo, hard[0]), lo)
            hi = np.where(np.isfinite(b_hi), np.minimum(b_hi, hard[1]), hi)
        out[name] = lo + (hi - lo) * rng.uniform(0.001, 0.999, n)
    return out


def _traced(fn, *args):
    """``fn(*args)`` with sympy functions in place of the ``math`` and ``numpy`` modules it (and the functions of
    its module it calls) uses; None when sympy cannot follow it."""
    raw = inspect.unwrap(fn)
    if not isinstance(raw, types.FunctionType):
        return None
    shim, env = types.SimpleNamespace(**_SYMPY), {}

    def rebuilt(f):
        return types.FunctionType(f.__code__, env, f.__name__, f.__defaults__, f.__closure__)
    for k, v in raw.__globals__.items():  # the helper functions of your file are traced too
        env[k] = shim if v is math or v is np else rebuilt(v) if isinstance(v, types.FunctionType) and \
            v.__globals__ is raw.__globals__ else v
    try:
        out = rebuilt(raw)(*args)
        return tuple(sp.sympify(x) for x in out) if isinstance(out, (tuple, list)) else sp.sympify(out)
    except Exception:  # noqa: BLE001 - anything sympy cannot follow (an if on a coordinate, a numpy-only call)
        return None


def _symbolic_vdot(L, p, names):
    """(V', claim, whether sympy reduces V' - claim to 0 (None: not tried, see :data:`MAX_OPS`)) as sympy
    expressions of t and the coordinates, or None when a function cannot be traced."""
    q = {k: sp.Symbol(k, positive=True) if v > 0 else sp.Symbol(k, real=True) for k, v in p.items()}
    args = [_SYMBOLS[n] for n in ("t", *names)]
    u = _traced(L.control, *args, q)
    V = _traced(L.lyapunov, *args[:-1] if L.family == "tv" else args, q)
    claim = sp.Integer(0) if L.vdot_claim is custom._zero else _traced(L.vdot_claim, *args, q)
    if u is None or V is None or claim is None or not isinstance(u, tuple) or len(u) != 2:
        return None
    law = (sym.vd * sp.cos(sym.e3) - u[0], -u[1]) if L.family == "tv" else u   # (4.1) with omega_d = 0
    vdot = sym._vdot(sym._Spec(L.key, L.title, L.family, law, V, claim)).subs(sym.wd, 0)
    values = {q[k]: v for k, v in p.items()}
    small = sp.count_ops(vdot - claim) <= MAX_OPS  # sympy's simplification of a long V' can take minutes
    return vdot.subs(values), claim.subs(values), sym._is_zero(vdot - claim) if small else None


def _rates(L, x: dict, u) -> dict:
    """The closed-loop rates of the coordinates V takes, numerically (the symbolic layer's kinematics)."""
    if L.family == "dfl":
        return {"ex": x["dex"], "ey": x["dey"], "dex": u[0], "dey": u[1]}
    if L.family == "polar":
        f = sp.lambdify((sym.r, sym.g, sym.d, sym.v_s, sym.w_s), sym._polar_rates(), "numpy")
        return dict(zip(("r", "gamma", "delta"), f(x["r"], x["gamma"], x["delta"], *u)))
    f = sp.lambdify((sym.e1, sym.e2, sym.e3, sym.v_s, sym.w_s, sym.vd, sym.wd), sym._tv_rates(), "numpy")
    v = x["vd"] * np.cos(x["e3"]) - u[0]
    return dict(zip(("e1", "e2", "e3"), f(x["e1"], x["e2"], x["e3"], v, -u[1], x["vd"], 0.0)))


def _numerical_vdot(L, p, names, x: dict) -> np.ndarray:
    """V' by a central difference of V along the closed-loop flow, at the states ``x``."""
    with np.errstate(all="ignore"):
        f = _rates(L, x, L.control(x["t"], *(x[n] for n in names), p))
        vnames = FAMILIES[L.family].lyapunov_args
        box = L.bounds(x["t"], p) if L.bounds else {}
        room = {n: np.minimum(1.0, np.minimum(x[n] - box[n][0], box[n][1] - x[n])) if n in box else 1.0 for n in vnames}
        # a step that moves each coordinate by at most H times its room to the bound (or H), a fast flow as a slow one
        h = H / (1 + sum(np.abs(f[n]) / room[n] for n in vnames))
        V = {s: np.asarray(L.lyapunov(x["t"] + s * h, *(x[n] + s * h * f[n] for n in vnames), p), float)
             for s in (-2, -1, 1, 2)}
        return (8 * (V[1] - V[-1]) - (V[2] - V[-2])) / (12 * h)   # fourth-order central difference


def _own_claim(L, reference, n: int, seed: int) -> dict:
    """V' <= 0 (and V' = claim) on ``n`` sampled states of a custom law."""
    fam, p, names = _setup(L, reference)
    x = _states(L, p, names, reference, n, seed)
    traced = _symbolic_vdot(L, p, names)
    method = "numerical" if traced is None else "symbolic"
    with np.errstate(all="ignore"):
        if traced:
            vals = {_SYMBOLS[k]: v for k, v in x.items()}
            vdot, claim = (sym._evaluate(e, vals) if e.free_symbols else np.full(n, float(e)) for e in traced[:2])
        else:
            vdot = _numerical_vdot(L, p, names, x)
            claim = np.broadcast_to(np.asarray(L.vdot_claim(x["t"], *(x[k] for k in names), p), float), (n,))
    has_claim = L.vdot_claim is not custom._zero
    tol = TOL[method]
    excess = {"V' > 0": vdot / (1 + np.abs(vdot)),
              "V' != claim": np.abs(vdot - claim) / (1 + np.abs(vdot) + np.abs(claim)) if has_claim else 0 * vdot}
    finite = np.isfinite(vdot) & np.isfinite(claim)
    worst = max(excess, key=lambda k: np.max(np.where(finite, excess[k], -np.inf)))
    i = int(np.argmax(np.where(finite, excess[worst], -np.inf)))
    holds = bool(excess[worst][i] <= tol)
    state = {k: mc.rounded(v[i], 6) for k, v in x.items()}
    if L.family == "polar":  # the pose of that state, inverting (3.1): a start you can simulate
        r, g, d = x["r"][i], x["gamma"][i], x["delta"][i]
        state["q0"] = [mc.rounded(-r * math.cos(d), 6), mc.rounded(-r * math.sin(d), 6), mc.rounded(d - g, 6)]
    big = vdot[i] if worst == "V' > 0" else vdot[i] - claim[i]
    return {"method": method, "states": n, "claim": "vdot_claim" if has_claim else None, "holds": holds,
            "reduced_by_sympy": None if traced is None or not has_claim or traced[2] is None else bool(traced[2]),
            "violated": None if holds else worst, "largest_violation": None if holds else mc.rounded(big, 6),
            "largest_vdot": mc.rounded(np.max(vdot[finite]), 6) if finite.any() else None,
            "nonfinite_states": int((~finite).sum()), "counterexample": None if holds else state}


# ----------------------------------------------------------------------------- bounds and convergence

def _runs(L, reference, n: int, seed: int, work: int) -> tuple[dict | None, dict]:
    """Bounds and convergence over ``n`` seeded feasible starts (one batch serves both)."""
    q0s, acc = mc.sample_poses(L, n, seed, reference)
    try:
        res, spent = simulate_batch(L, q0s, reference=reference, max_work=work), None
    except SimulationError as exc:  # a spent budget (a stiff or slow closed loop): the runs so far
        if not isinstance(exc.result, BatchResult):
            raise
        res, spent = exc.result, " ".join(str(exc).split())
    res = {k: getattr(res, k) for k in ("time_to_goal", "final_error", "status", "violated")}

    def pose(i):
        return [mc.rounded(v) for v in q0s[i]]
    bounds = None
    if L.bounds is not None:
        crossed = np.zeros(n, bool)
        for v in res["violated"].values():
            crossed |= v
        listed = [{"q0": pose(i), "crossed": [k for k, v in res["violated"].items() if v[i]]}
                  for i in np.flatnonzero(crossed)]
        bounds = {"starts": n, "acceptance": mc.rounded(acc), "held": not crossed.any(),
                  "crossed": int(crossed.sum()), "counterexamples": listed[:N_LISTED]}
    ttg, err = res["time_to_goal"], res["final_error"]
    ok = np.isfinite(ttg)
    conv = {"starts": n, "horizon": L.t_final[reference or "none"], "settled": int(ok.sum()),
            "unfinished": int((res["status"] == "budget").sum()),
            "median_settling_time": mc.rounded(np.median(ttg[ok]), 3) if ok.any() else None,
            "largest_settling_time": mc.rounded(np.max(ttg[ok]), 3) if ok.any() else None,
            "largest_final_error": mc.rounded(np.max(err), 6),
            "budget_spent": spent, "not_settled": [{"q0": pose(i), "final_error": mc.rounded(err[i], 6)} for i in np.flatnonzero(~ok)[:N_LISTED]]}
    return bounds, conv
