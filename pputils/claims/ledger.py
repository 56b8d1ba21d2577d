"""The ledger of the thesis' claims: one entry per qualitative statement about a figure or a law.

Each :class:`Claim` holds the thesis' words (a short quote and where it stands), the
measurement that decides it (a function of :mod:`pputils.figures.measures` applied to the
runs of :mod:`pputils.figures`, with its settings; for an analytic statement of the appendices,
a sympy check of :mod:`pputils.verification.symbolic`) and the criterion that turns the measured
numbers into a verdict: ``holds``, ``fails`` or ``qualified`` (holds with a qualification,
stated in the note). :func:`evaluate` runs a claim; :func:`evaluate_all` runs them all.

The runs come from the cached run functions of the figure modules, so in a chapter notebook
the claims cost nothing beyond the figures already drawn. The whole ledger takes about 45 s of
CPU time (measured on 105 claims), half of it the gain search of Fig 4.15
(:mod:`pputils.figures.tuning`) and 7 s the first sympy check (importing the symbolic module).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..figures import measures as m
from . import search

__all__ = ["Claim", "Verdict", "CLAIMS", "HOLDS", "FAILS", "QUALIFIED", "VERDICTS", "evaluate", "evaluate_all", "claims_of"]

HOLDS = "holds"
FAILS = "fails"
QUALIFIED = "qualified"
VERDICTS = (HOLDS, QUALIFIED, FAILS)


@dataclass(frozen=True)
class Claim:
    """One statement of the thesis and how it is decided.

    Attributes
    ----------
    id : str
        Stable identifier, ``"<figure, equation or proposition>/<topic>"`` (``"3.3/faster"``, ``"C.13/Vdot"``,
        ``"P3.1/global"``).
    chapter : int
        Thesis chapter.
    subject : str
        The figure or equation the claim is about ("Fig 3.3", "(3.14)").
    where : str
        Where the claim stands in the thesis (section).
    quote : str
        The thesis' words, at most about fifteen.
    measure : str
        What is measured, with which function and settings.
    criterion : str
        How the numbers decide the verdict.
    compute : callable
        Returns ``(numbers, verdict, note)``.
    """

    id: str
    chapter: int
    subject: str
    where: str
    quote: str
    measure: str
    criterion: str
    compute: Callable[[], tuple[dict, str, str]] = field(repr=False, compare=False)


@dataclass(frozen=True)
class Verdict:
    """The outcome of a claim: measured numbers (rounded for display), verdict and note."""

    claim: Claim
    numbers: dict
    verdict: str
    note: str

    def numbers_text(self) -> str:
        parts = ((k, _fmt(v)) for k, v in self.numbers.items())
        return "; ".join(f"{k} {t}" if t[0] in "<>" else f"{k} = {t}" for k, t in parts)


#: below this, a measured number is round-off (its digits depend on the CPU's floating-point
#: paths): it is printed as "< 1e-12", so that the saved outputs are the same on every machine
ROUND_OFF = 1e-12


def _fmt(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if math.isinf(v):
            return "inf"
        if abs(v) < ROUND_OFF:  # 0 included: an exact 0 on one CPU is 1e-16 on another
            return f"> -{ROUND_OFF:.0e}" if v < 0 else f"< {ROUND_OFF:.0e}"
        return f"{v:.3g}"
    return str(v)


CLAIMS: dict[str, Claim] = {}


def claim(id: str, chapter: int, subject: str, where: str, quote: str, measure: str, criterion: str):
    """Register the decorated function as the computation of a claim."""
    def deco(fn):
        if id in CLAIMS:
            raise ValueError(f"claim {id!r} registered twice")
        CLAIMS[id] = Claim(id, chapter, subject, where, quote, measure, criterion, fn)
        return fn
    return deco


def evaluate(claim_or_id: "Claim | str") -> Verdict:
    """Run the measurement of one claim and return its :class:`Verdict`."""
    c = CLAIMS[claim_or_id] if isinstance(claim_or_id, str) else claim_or_id
    numbers, verdict, note = c.compute()
    if verdict not in VERDICTS:
        raise ValueError(f"claim {c.id}: verdict {verdict!r} is not one of {VERDICTS}")
    clean = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in numbers.items()}
    return Verdict(c, clean, verdict, note)


def claims_of(chapter: int | None = None) -> list[Claim]:
    """The registered claims, in thesis order, optionally of one chapter."""
    return [c for c in CLAIMS.values() if chapter is None or c.chapter == chapter]


def evaluate_all(chapter: int | None = None) -> list[Verdict]:
    """Evaluate every claim (of one chapter, if given)."""
    return [evaluate(c) for c in claims_of(chapter)]


def _v(ok: bool, qualified: bool = False) -> str:
    return HOLDS if ok and not qualified else (QUALIFIED if ok else FAILS)


# ============================================================================= run access (lazy imports)

def _fp():
    from ..figures import polar
    return polar


def _ftv():
    from ..figures import time_varying
    return time_varying


def _ros():
    from ..figures import ros
    return ros


def ttg(res, tol: float = m.GOAL_TOL):
    """The book's time to goal of a simulation result (settling of the pose error below ``tol``)."""
    return m.settling_time(res.t, res.goal_error, tol)


def coord_settling(res, name: str, tol: float = m.GOAL_TOL):
    """Settling time of |coordinate| below ``tol``."""
    return m.settling_time(res.t, np.abs(res.coords[name]), tol)


def _min_margin(margins: dict) -> float:
    return min(v["margin"] if isinstance(v, dict) else float(v) for v in margins.values())


def _all_respected(res) -> bool:
    return res.status != "violated" and all(v["respected"] for v in res.margins().values())


def _bounded(run, *args, **kw):
    """``run(*args, **kw)`` of a figure module with a bound crossing returned (status "violated",
    the trajectory up to it) instead of raised, so that a bound claim can fail rather than crash."""
    from ..figures import plotting
    with plotting.show_crossings():
        return run(*args, **kw)


# ============================================================================= chapter 2

@claim("2.2/bounded", 2, "Fig 2.2", "section 2.2", "the term ε/e is bounded and it is equal to E as e = 0",
       "pputils.performance.eps_over_e on 2001 points of the open domain (-Mρ, ρ) at t = 1 s "
       "(ρ0 = 10, ρ∞ = 0.1, L = 2, M = 0.8), and at e = 0",
       "holds if every value is finite and the value at e = 0 equals E = (1+M)/(ρM) to 1e-9")
def _c_2_2():
    from .. import performance as pf
    rh = float(pf.rho(1.0, 10.0, 0.1, 2.0))
    e = np.linspace(-0.8 * rh, rh, 2003)[1:-1]
    r = pf.eps_over_e(e, rh, 0.8)
    at0 = float(pf.eps_over_e(0.0, rh, 0.8))
    E = float(pf.E_limit(rh, 0.8))
    ok = bool(np.all(np.isfinite(r))) and abs(at0 - E) < 1e-9
    return {"E": E, "eps/e at 0": at0, "largest value on the grid": float(np.max(r))}, _v(ok), \
        "finite on the open domain; it grows without bound only at its ends"


@claim("2.3/converge", 2, "Fig 2.3a", "section 2.3", "convergence of e, that is of x and y, to zero",
       "law (2.19), pputils defaults (the thesis gives none): settling time of the distance to the goal below 0.01 m",
       "holds if the distance settles within the run (15 s)")
def _c_2_3a():
    res = _fp().run_2_3()
    t = ttg(res)
    return {"time to goal [s]": t, "final distance [m]": float(res.goal_error[-1])}, _v(t is not None), ""


@claim("2.3/bounds", 2, "Fig 2.3b-c", "section 2.3", "prescribed performance limits are fulfilled",
       "law (2.19): smallest distance of x and y to their envelopes over the run (SimulationResult.margins)",
       "holds if both margins are positive")
def _c_2_3b():
    res = _bounded(_fp().run_2_3)
    mg = res.margins()
    return {"margin x [m]": mg["ex"]["margin"], "margin y [m]": mg["ey"]["margin"]}, _v(_all_respected(res)), ""


@claim("2.21/Vdot", 2, "(2.21)", "section 2.3", "dV/dt = -ė'K_v ė - e'α'K_v α e ≤ 0",
       "law (2.19) run of Fig 2.3: total increase of V (2.20) between samples, and the largest gap between "
       "dV/dt (finite differences) and the printed (2.21)",
       "holds if V never increases (total increase < 1e-6) and the printed expression matches (gap < 1e-2); "
       "qualified if only the sign holds")
def _c_2_21():
    res = _fp().run_2_3()
    inc = m.total_increase(res.V)
    gap = float(np.max(np.abs(np.gradient(res.V, res.t) - res.Vdot_claim)))
    sign_ok = inc < 1e-6
    return {"total increase of V": inc, "largest |dV/dt - (2.21)|": gap}, \
        _v(sign_ok, qualified=gap >= 1e-2), \
        "V never increases, but the printed (2.21) drops the cross term -2α ė'K_v e" if gap >= 1e-2 else ""


# ============================================================================= chapter 3

def path_gap(a, b) -> float:
    """Largest distance [m] between the positions of two runs sampled on the same grid (over the shorter run)."""
    n = min(a.t.size, b.t.size)
    return float(np.max(np.hypot(a.x[:n] - b.x[:n], a.y[:n] - b.y[:n])))


def total_variation(x) -> float:
    """Sum of |x[i+1] - x[i]|: |x(0) - x(end)| for a monotone signal, more for every overshoot."""
    return m.total_increase(x) + m.total_increase(-np.asarray(x, dtype=float))


#: two starts 2 mm apart on either side of the half-line where γ jumps between π and -π (the robot
#: at (1, 0) facing away from the goal); the continuity claim compares their paths
SPLIT_STARTS = ((1.0, 1e-3, 0.0), (1.0, -1e-3, 0.0))


@claim("3.1/Vdot", 3, "(3.3)", "section 3.1", "V̇ = -k1 r² cos²γ - k2 γ² ≤ 0",
       "sympy: V' of V = (r² + γ² + k3δ²)/2 along (3.2) with law (3.3) minus the printed V̇ "
       "(pputils.verification.symbolic.lyapunov_check), and the total increase of V along the run of Fig 3.2",
       "holds if the residual is zero (symbolically, or at 1000 random points) and V never increases (< 1e-6)")
def _c_3_1v():
    from ..verification.symbolic import lyapunov_check
    chk = lyapunov_check("3.3")
    inc = m.total_increase(_fp().run_3_2().V)
    return {"largest |V' - printed V̇|": chk.max_abs_residual, "decided by": chk.decided_by,
            "total increase of V": inc}, _v(chk.holds and inc < 1e-6), ""


@claim("3.1/inputs-bounded", 3, "(3.3)", "section 3.1", "The control inputs are bounded and well defined for all the values of γ",
       "sympy limit at γ = 0 of sin γ cos γ / γ, the only 0/0 factor of (3.3), and its largest |value| on 20001 "
       "points of [-π, π] (pputils.performance.sincos_over)",
       "holds if the limit is finite and the factor stays within [-1, 1], so |ω| ≤ k2|γ| + k1|γ + k3δ|")
def _c_3_1b():
    import sympy as sp
    from .. import performance as pf
    g = sp.Symbol("gamma", real=True)
    lim = sp.limit(sp.sin(g) * sp.cos(g) / g, g, 0)
    peak = float(np.max(np.abs(pf.sincos_over(np.linspace(-np.pi, np.pi, 20001)))))
    return {"limit at γ = 0": str(lim), "largest |sin γ cos γ / γ|": peak}, \
        _v(bool(lim.is_finite) and peak <= 1 + 1e-12), ""


@claim("3.1/discontinuous", 3, "(3.3)", "section 3.1", "the behavior ... is not continuous with respect to the initial state",
       "law (3.3), k = (1, 3, 2), from (1, ±0.001, 0): two starts 2 mm apart on either side of the half-line where "
       "γ jumps between π and -π (facing away from the goal); largest distance between the two paths",
       "holds if the paths separate by more than 100 times the distance of the starts")
def _c_3_1d():
    fp = _fp()
    a, b = (fp.run("3.3", q) for q in SPLIT_STARTS)
    start = math.dist(SPLIT_STARTS[0][:2], SPLIT_STARTS[1][:2])
    gap = path_gap(a, b)
    return {"distance of the starts [m]": start, "largest distance of the paths [m]": gap}, _v(gap > 100 * start), ""


#: seeded feasible starts per proposition claim (the sampler of the Monte Carlo appendix)
GLOBAL_STARTS, GLOBAL_SEED = 20, 2013


@functools.lru_cache(maxsize=None)
def _global_batch(law: str) -> dict:
    from ..verification import montecarlo as mc
    q0s, _ = mc.sample_poses(law, GLOBAL_STARTS, GLOBAL_SEED)
    return mc.run_batch(law, q0s)


def _global(law: str) -> tuple[dict, str, str]:
    """Proposition claim: every sampled start settles at the goal pose within the law's run and crosses no bound."""
    b = _global_batch(law)
    n = b["time_to_goal"].size
    settled = int(np.isfinite(b["time_to_goal"]).sum())
    crossed = int(sum(v.sum() for v in b["violated"].values()))
    stuck = int(np.sum(~np.isfinite(b["time_to_goal"]) & (b["status"] == "singular")))
    ok = crossed == 0 and settled == n
    part = crossed == 0 and settled >= 0.9 * n
    return {"starts": n, "settle within the run": settled, "cross a bound": crossed,
            "largest final pose error": float(np.max(b["final_error"]))}, \
        (HOLDS if ok else QUALIFIED if part else FAILS), \
        ("" if ok else f"{n - settled} of {n} starts end above the goal tolerance"
         + (f" ({stuck} stop at r = 0, where the polar law is singular, with the heading still off)" if stuck else "")
         + (f"; {crossed} cross a bound" if crossed else ""))


_GLOBAL_MEASURE = ("{n} seeded feasible starts in [-2, 2]² (pputils.verification.montecarlo.sample_poses, seed {s}), "
                   "batch simulation at the figure's settings and run length: starts whose pose error settles below 0.01, "
                   "bound crossings")
_GLOBAL_CRITERION = ("holds if every start settles and none crosses a bound; qualified if at least 90 % settle and "
                     "none crosses; fails otherwise")


@claim("3.2/converge", 3, "Fig 3.2", "section 3.1", "all the coordinates converge",
       "law (3.3), k = (1, 3, 2): time to goal (settling of the pose error below 0.01)",
       "holds if the pose error settles within the run")
def _c_3_2():
    res = _fp().run_3_2()
    t = ttg(res)
    return {"time to goal [s]": t}, _v(t is not None), ""


@claim("3.2/natural", 3, "Fig 3.2", "section 3.1", "we obtain a natural movement for the vehicle",
       "law (3.3): direction reversals of v (sign changes, |v| > 1e-3) and path length / straight-line distance",
       "holds if the robot never reverses and the path is at most 1.3 times the straight line")
def _c_3_2n():
    res = _fp().run_3_2()
    rv, pr = m.reversals(res.v), m.path_ratio(res.x, res.y)
    return {"reversals": rv, "path / straight line": pr}, _v(rv == 0 and pr <= 1.3), ""


@claim("3.3/converge", 3, "Fig 3.3", "section 3.2", "all the polar coordinates converge to the desired values",
       "law (3.5), k = (0.02, 20, 2), envelope on r of Fig 3.10 (assumed): time to goal",
       "holds if the pose error settles within the run")
def _c_3_3c():
    t = ttg(_fp().run_3_3())
    return {"time to goal [s]": t}, _v(t is not None), ""


@claim("3.3/faster", 3, "Fig 3.3", "section 3.2", "the convergence is faster than in the previous case",
       "time to goal of law (3.5) (Fig 3.3) and of law (3.3) (Fig 3.2)",
       "holds if (3.5) reaches the goal first")
def _c_3_3f():
    fp = _fp()
    a, b = ttg(fp.run_3_3()), ttg(fp.run_3_2())
    return {"(3.5) [s]": a, "(3.3) [s]": b}, _v(a is not None and b is not None and a < b), ""


@claim("3.3/inputs-vanish", 3, "Fig 3.3", "section 3.2", "the input signals vanish in short time as well",
       "law (3.5): vanish_time, the time after which |v| and |ω| stay below 0.05, against the time to goal",
       "holds if the inputs vanish no later than 1.5 times the time to goal")
def _c_3_3v():
    res = _fp().run_3_3()
    tv, tg = m.vanish_time(res.t, res.v, res.omega), ttg(res)
    return {"inputs below 0.05 after [s]": tv, "time to goal [s]": tg}, \
        _v(tv is not None and tg is not None and tv <= 1.5 * tg), ""


@claim("3.3/steer-higher", 3, "Fig 3.3", "section 3.2", "higher values are required for the initial steering velocity",
       "peak |ω| over the first 0.5 s, law (3.5) (Fig 3.3) against law (3.3) (Fig 3.2)",
       "holds if the peak of (3.5) is larger")
def _c_3_3s():
    fp = _fp()
    a, b = fp.run_3_3(), fp.run_3_2()
    pa, pb = m.peak_abs(a.t, a.omega, 0, 0.5), m.peak_abs(b.t, b.omega, 0, 0.5)
    return {"(3.5) [rad/s]": pa, "(3.3) [rad/s]": pb}, _v(pa > pb), ""


@claim("3.3/steer-cause", 3, "Fig 3.3", "section 3.2", "this fact is related to the control coefficients k1, k2, k3",
       "law (3.5) at t = 0: share of the gain term k2·γ(0) in ω(0); ω(0) with the envelope's decay slowed "
       "to l = 0.3 (α ten times smaller)",
       "holds if the gain term is more than half of ω(0); qualified if the envelope terms (α, which enter "
       "multiplied by k3) carry most of it (slowing the envelope halves ω(0) at least); fails otherwise")
def _c_3_3cause():
    fp = _fp()
    res = fp.run_3_3()
    w0 = float(res.omega[0])
    k2term = float(res.params["k2"] * res.gamma[0])
    slow = float(fp.run_3_3(l=0.3).omega[0])
    share = k2term / w0
    envelope = abs(slow) < 0.5 * abs(w0)   # the α terms (which k3 scales) carry most of ω(0)
    return {"ω(0) [rad/s]": w0, "k2·γ(0) [rad/s]": k2term, "share of k2·γ(0)": share,
            "ω(0) with l = 0.3 [rad/s]": slow}, (HOLDS if share > 0.5 else QUALIFIED if envelope else FAILS), \
        ("most of ω(0) comes from the envelope terms in α (scaled by k3), not from k2" if share <= 0.5 and envelope
         else "")


@claim("3.5/faster-equal-gains", 3, "Fig 3.5", "section 3.2", "on equal terms ... faster than the original one",
       "equal gains k = (3, 20, 5): time to goal of (3.5) and (3.3)",
       "holds if (3.5) reaches the goal first")
def _c_3_5f():
    o, p = _fp().run_3_5()
    a, b = ttg(p), ttg(o)
    return {"(3.5) [s]": a, "(3.3) [s]": b}, _v(a is not None and b is not None and a < b), ""


@claim("3.5/less-regular", 3, "Fig 3.5", "section 3.2", "the resulting behavior is less regular",
       "equal gains k = (3, 20, 5): sign changes of γ and of ω (|·| > 1e-3) under (3.5) and (3.3)",
       "holds if (3.5) has more sign changes of γ or ω than (3.3)")
def _c_3_5r():
    o, p = _fp().run_3_5()
    n = {"γ sign changes (3.5)": m.reversals(p.gamma), "γ sign changes (3.3)": m.reversals(o.gamma),
         "ω sign changes (3.5)": m.reversals(p.omega), "ω sign changes (3.3)": m.reversals(o.omega)}
    ok = n["γ sign changes (3.5)"] > n["γ sign changes (3.3)"] or n["ω sign changes (3.5)"] > n["ω sign changes (3.3)"]
    return n, _v(ok), ""


@claim("3.4/bound", 3, "Fig 3.4", "section 3.2", "r evolves within the prescribed performance predefined bounds",
       "law (3.5), run of Fig 3.3: smallest distance of r to (-Mρ, ρ)", "holds if the margin is positive")
def _c_3_4():
    res = _bounded(_fp().run_3_3)
    return {"margin [m]": res.margins()["r"]["margin"]}, _v(_all_respected(res)), ""


@claim("P3.1/global", 3, "Prop. 3.1, law (3.5)", "section 3.2", "globally asymptotically driven to the posture ... r respects the prescribed limits",
       _GLOBAL_MEASURE.format(n=GLOBAL_STARTS, s=GLOBAL_SEED), _GLOBAL_CRITERION)
def _c_p31():
    return _global("3.5")


@claim("3.6/Vdot", 3, "(3.6)", "section 3.2", "provided that k3 ≥ 1 ... V̇ is non-increasing",
       "law (3.5), run of Fig 3.3: total increase of V (3.4) between samples", "holds if below 1e-6")
def _c_3_6v():
    inc = m.total_increase(_fp().run_3_3().V)
    return {"total increase of V": inc}, _v(inc < 1e-6), ""


@claim("3.6/converge", 3, "Fig 3.6", "section 3.3.3", "all the coordinates converge to the desired position",
       "law (3.9), k = (1, 3, 2): time to goal", "holds if the pose error settles within the run")
def _c_3_6c():
    t = ttg(_fp().run_3_6())
    return {"time to goal [s]": t}, _v(t is not None), ""


@claim("3.6/natural", 3, "Fig 3.6", "section 3.3.3", "the vehicle performs a natural maneuver",
       "law (3.9): reversals of v and path length / straight line",
       "holds if no reversal and the path is at most 1.3 times the straight line")
def _c_3_6n():
    res = _fp().run_3_6()
    rv, pr = m.reversals(res.v), m.path_ratio(res.x, res.y)
    return {"reversals": rv, "path / straight line": pr}, _v(rv == 0 and pr <= 1.3), ""


@claim("3.6/inputs-vanish", 3, "Fig 3.6", "section 3.3.3", "the input controllers vanish in short time and remain bounded",
       "law (3.9): peak |v|, |ω| and vanish_time (|v|, |ω| < 0.05) against the time to goal",
       "holds if the peaks are finite and the inputs vanish no later than 1.5 times the time to goal")
def _c_3_6v():
    res = _fp().run_3_6()
    tv, tg = m.vanish_time(res.t, res.v, res.omega), ttg(res)
    return {"peak |ω| [rad/s]": m.peak_abs(res.t, res.omega), "inputs below 0.05 after [s]": tv,
            "time to goal [s]": tg}, _v(tv is not None and tg is not None and tv <= 1.5 * tg), ""


@claim("3.7/bound", 3, "Fig 3.7", "section 3.3.3", "the coordinate γ never leaves the defined set of values",
       "law (3.9): smallest distance of γ to ±π/2", "holds if positive")
def _c_3_7():
    res = _bounded(_fp().run_3_6)
    return {"margin [rad]": res.margins()["gamma"]["margin"]}, _v(_all_respected(res)), ""


@claim("3.10/Vdot", 3, "(3.10)", "section 3.3.3", "the first derivative of (3.8) is negative semidefinite",
       "law (3.9): total increase of V (3.8) between samples", "holds if below 1e-6")
def _c_3_10v():
    inc = m.total_increase(_fp().run_3_6().V)
    return {"total increase of V": inc}, _v(inc < 1e-6), ""


@claim("P3.2/global", 3, "Prop. 3.2, law (3.9)", "section 3.3.3", "globally asymptotically driven to the posture ... γ respects the prescribed limits",
       _GLOBAL_MEASURE.format(n=GLOBAL_STARTS, s=GLOBAL_SEED), _GLOBAL_CRITERION)
def _c_p32():
    return _global("3.9")


def _r38():
    """(corrected 3.13c, printed 3.13) runs of Figs 3.8-3.9."""
    fp = _fp()
    return fp.run_3_8(corrected=True), fp.run_3_8(corrected=False)


@claim("3.8/gamma-faster", 3, "Fig 3.8", "section 3.3.3", "the convergence of the γ coordinate evolves faster than in the previous case",
       "settling time of |γ| below 0.01 rad and below 0.05 rad: law (3.13c) (Fig 3.8) against (3.9) (Fig 3.6)",
       "holds if (3.13c) settles first at both levels; qualified if only at 0.05")
def _c_3_8g():
    c, _ = _r38()
    b = _fp().run_3_6()
    a1, b1 = coord_settling(c, "gamma"), coord_settling(b, "gamma")
    a5, b5 = coord_settling(c, "gamma", 0.05), coord_settling(b, "gamma", 0.05)
    at1 = a1 is not None and b1 is not None and a1 < b1
    at5 = a5 is not None and b5 is not None and a5 < b5
    return {"(3.13c) < 0.01 [s]": a1, "(3.9) < 0.01 [s]": b1, "(3.13c) < 0.05 [s]": a5, "(3.9) < 0.05 [s]": b5}, \
        _v(at5, qualified=not at1), ("faster only to 0.05 rad; slower to 0.01 rad" if at5 and not at1 else "")


@claim("3.8/gamma-swing", 3, "Fig 3.8", "section 3.3.3", "its maximum oscillating amplitude is bigger",
       "swing of γ to the side opposite to γ(0): (3.13c) against (3.9)", "holds if larger under (3.13c)")
def _c_3_8s():
    c, _ = _r38()
    a, b = m.swing(c.gamma), m.swing(_fp().run_3_6().gamma)
    return {"(3.13c) [rad]": a, "(3.9) [rad]": b}, _v(a > b), ""


@claim("3.8/delta-slower", 3, "Fig 3.8", "section 3.3.3", "the convergence of δ is slower in this case",
       "settling time of |δ| below 0.01 rad: (3.13c) against (3.9)", "holds if later under (3.13c)")
def _c_3_8d():
    c, _ = _r38()
    a, b = coord_settling(c, "delta"), coord_settling(_fp().run_3_6(), "delta")
    return {"(3.13c) [s]": a, "(3.9) [s]": b}, _v(a is not None and b is not None and a > b), ""


@claim("3.8/steer-higher", 3, "Fig 3.8", "section 3.3.3", "the control requires higher initial values for the steering velocity",
       "peak |ω| over the first 1 s: (3.13c) against (3.9)", "holds if larger under (3.13c)")
def _c_3_8w():
    c, _ = _r38()
    b = _fp().run_3_6()
    a, bb = m.peak_abs(c.t, c.omega, 0, 1), m.peak_abs(b.t, b.omega, 0, 1)
    return {"(3.13c) [rad/s]": a, "(3.9) [rad/s]": bb}, _v(a > bb), ""


def _changed(a, b, share: float = 0.2) -> bool:
    """``b`` differs from ``a`` by more than ``share`` of ``a`` (a settling time that disappears counts)."""
    if a is None or b is None:
        return (a is None) != (b is None)
    return abs(b - a) > share * abs(a)


@claim("3.8/steer-cause", 3, "Fig 3.8", "section 3.3.3", "These facts are related to the modulating function, which affects also ... ω",
       "law (3.13c), Fig 3.8: peak |ω| over the first 1 s and settling of |δ| below 0.01 rad, with ρ(t) as in the "
       "figure (L = 2) and decaying ten times slower (L = 0.2)",
       "holds if the slower envelope changes both the steering peak and the δ settling time by more than 20 %; "
       "qualified if one of them")
def _c_3_8c():
    fp = _fp()
    a, b = fp.run_3_8(corrected=True), fp.run_3_8(corrected=True, l=0.2)
    pa, pb = m.peak_abs(a.t, a.omega, 0, 1), m.peak_abs(b.t, b.omega, 0, 1)
    da, db = coord_settling(a, "delta"), coord_settling(b, "delta")
    w, d = _changed(pa, pb), _changed(da, db)
    return {"peak |ω| L = 2 [rad/s]": pa, "peak |ω| L = 0.2 [rad/s]": pb, "δ settles, L = 2 [s]": da,
            "δ settles, L = 0.2 [s]": db}, (HOLDS if w and d else QUALIFIED if w or d else FAILS), \
        ("" if w == d else "the envelope changes the steering peak only" if w else "the envelope changes the δ settling only")


@claim("3.8/converge-printed", 3, "Fig 3.8 (3.13 as printed)", "section 3.3.3 (Prop. of (3.13))",
       "the convergence of the coordinates can be carried on",
       "law (3.13) as printed, 30 s: time to goal and final heading error",
       "holds if the pose error settles within the run")
def _c_3_8p():
    _, p = _r38()
    t = ttg(p)
    return {"time to goal [s]": t, "final |θ| [rad]": abs(float(p.theta[-1]))}, _v(t is not None), \
        "the printed law reaches the position but not the heading; the numbered figure uses (3.13c)"


@claim("3.8/converge-corrected", 3, "Fig 3.8", "section 3.3.3", "the convergence of the coordinates can be carried on",
       "law (3.13c), 30 s: time to goal", "holds if the pose error settles within the run")
def _c_3_8cc():
    c, _ = _r38()
    t = ttg(c)
    return {"time to goal [s]": t}, _v(t is not None), ""


@claim("3.14/Vdot", 3, "(3.14)", "section 3.3.3", "the first derivative of (3.12) wrt to time is negative semidefinite",
       "total increase of V (3.12) between samples along (3.13) as printed and along (3.13c)",
       "holds if below 1e-6 along the printed law; the corrected law's value is reported")
def _c_3_14():
    c, p = _r38()
    a, b = m.total_increase(p.V), m.total_increase(c.V)
    return {"printed (3.13)": a, "corrected (3.13c)": b}, _v(a < 1e-6), \
        "V increases along the printed law; the derivation's law (3.13c) gives (3.14)" if a >= 1e-6 else ""


@claim("3.9a/barrier", 3, "Fig 3.9a", "section 3.3.3", "this part of Lyapunov function converges to zero and ... fast dynamics",
       "-ln cos(γ/ρ) under (3.13c) (and printed (3.13)): largest value over the last 10 s, and the time after which "
       "it stays below 0.01",
       "holds if under (3.13c) it ends below 1e-3 and settles below 0.01 within half the run")
def _c_3_9a():
    c, p = _r38()
    bc = -np.log(np.cos(c.gamma / c.rho))
    bp = -np.log(np.cos(p.gamma / p.rho))
    tail_c, tail_p = m.tail_max(c.t, bc), m.tail_max(p.t, bp)
    ts = m.settling_time(c.t, bc, 0.01)
    ok = tail_c < 1e-3 and ts is not None and ts <= 0.5 * float(c.t[-1])
    return {"(3.13c) last-10-s max": tail_c, "(3.13c) below 0.01 after [s]": ts, "printed last-10-s max": tail_p}, \
        _v(ok), "the printed law's barrier term does not die out" if tail_p > 1e-2 else ""


@claim("3.9b/bound", 3, "Fig 3.9b", "section 3.3.3", "this bounds are fully satisfied",
       "smallest distance of γ to ±(π/2)ρ(t) under (3.13c) and printed (3.13)", "holds if both positive")
def _c_3_9b():
    c, p = _bounded(_r38)
    return {"margin (3.13c) [rad]": c.margins()["gamma"]["margin"], "margin (3.13) [rad]": p.margins()["gamma"]["margin"]}, \
        _v(_all_respected(c) and _all_respected(p)), ""


def _chapter3_runs() -> dict:
    fp = _fp()
    return {"3.3": fp.run_3_2(), "3.5": fp.run_3_3(), "3.9": fp.run_3_6(), "3.13c": fp.run_3_8(corrected=True)}


@claim("3.10/much-faster", 3, "Fig 3.10", "section 3.4", "the convergence is much faster than in the previous cases",
       "time to goal of (3.16) (Fig 3.10) against (3.3), (3.5), (3.9), (3.13c) at their figures' settings",
       "holds if (3.16) is at least twice as fast as the fastest of the others")
def _c_3_10f():
    a = ttg(_fp().run_3_10())
    others = {k: ttg(r) for k, r in _chapter3_runs().items()}
    best = min(v for v in others.values() if v is not None)
    return {"(3.16) [s]": a, **{f"{k} [s]": v for k, v in others.items()}}, _v(a is not None and 2 * a <= best), ""


@claim("3.10/all-coords-faster", 3, "Fig 3.10", "section 3.4", "All the coordinates converge faster",
       "settling times of |r|, |γ|, |δ| below 0.01 under (3.16) against the same under (3.3), (3.5), (3.9), (3.13c)",
       "holds if each coordinate settles first under (3.16)")
def _c_3_10a():
    a = _fp().run_3_10()
    nums, ok = {}, True
    for name in ("r", "gamma", "delta"):
        mine = coord_settling(a, name)
        others = [coord_settling(r, name) for r in _chapter3_runs().values()]
        best = min(v for v in others if v is not None)
        nums[f"{name} (3.16) [s]"], nums[f"{name} best other [s]"] = mine, best
        ok = ok and mine is not None and mine < best
    return nums, _v(ok), ""


@claim("3.10/swing-between", 3, "Fig 3.10", "section 3.4", "amplitude of γ is bigger ... than (3.5), but smaller ... (3.13)",
       "swing of γ opposite to γ(0): (3.16) against (3.5) (Fig 3.3) and (3.13c) (Fig 3.8)",
       "holds if swing(3.5) < swing(3.16) < swing(3.13c)")
def _c_3_10s():
    fp = _fp()
    a, b, c = m.swing(fp.run_3_10().gamma), m.swing(fp.run_3_3().gamma), m.swing(fp.run_3_8(corrected=True).gamma)
    return {"(3.16) [rad]": a, "(3.5) [rad]": b, "(3.13c) [rad]": c}, _v(b < a < c), ""


@claim("3.10/steer-higher", 3, "Fig 3.10", "section 3.4", "requires also higher initial values for the steering velocity",
       "peak |ω| over the first 0.5 s: (3.16) against (3.3), (3.5), (3.9), (3.13c)",
       "holds if above all four; qualified if above at least three; fails otherwise")
def _c_3_10w():
    a = _fp().run_3_10()
    pa = m.peak_abs(a.t, a.omega, 0, 0.5)
    others = {k: m.peak_abs(r.t, r.omega, 0, 0.5) for k, r in _chapter3_runs().items()}
    n = sum(pa > v for v in others.values())
    lower = [k for k, v in others.items() if v >= pa]
    return {"(3.16) [rad/s]": pa, **{f"{k} [rad/s]": v for k, v in others.items()}}, \
        (HOLDS if n == 4 else QUALIFIED if n >= 3 else FAILS), \
        (f"not higher than under ({', '.join(lower)})" if lower else "")


@claim("3.10/steer-cause", 3, "Fig 3.10", "section 3.4", "This is due also to the parameters and to the modulating function",
       "law (3.16), Fig 3.10: peak |ω| over the first 0.5 s at the figure's settings, with k2 halved (10) and with "
       "ρ_γ(t) decaying ten times slower (L_γ = 0.4)",
       "holds if each change moves the peak by more than 20 %; qualified if one does")
def _c_3_10c():
    fp = _fp()
    runs = {"figure": fp.run_3_10(), "k2 = 10": fp.run_3_10(k2=10.0), "L_γ = 0.4": fp.run_3_10(l_g=0.4)}
    p = {k: m.peak_abs(r.t, r.omega, 0, 0.5) for k, r in runs.items()}
    gain, env = _changed(p["figure"], p["k2 = 10"]), _changed(p["figure"], p["L_γ = 0.4"])
    return {f"{k} [rad/s]": v for k, v in p.items()}, (HOLDS if gain and env else QUALIFIED if gain or env else FAILS), \
        ("" if gain == env else "the gains move the peak, the modulating function does not" if gain
         else "the modulating function moves the peak, the gains do not")


@claim("3.11a/barrier", 3, "Fig 3.11a", "section 3.4", "converges to zero and also has a fast dynamics",
       "-ln cos(γ/ρ_γ) under (3.16): value at the end and the time after which it stays below 0.01",
       "holds if it ends below 1e-3 and settles below 0.01 before the time to goal")
def _c_3_11a():
    res = _fp().run_3_10()
    b = -np.log(np.cos(res.gamma / res.rho_g))
    ts = m.settling_time(res.t, b, 0.01)
    tg = ttg(res)
    return {"final value": float(b[-1]), "below 0.01 after [s]": ts, "time to goal [s]": tg}, \
        _v(b[-1] < 1e-3 and ts is not None and tg is not None and ts <= tg), ""


@claim("3.11b/gamma-bound", 3, "Fig 3.11b", "section 3.4", "these bounds are fully satisfied (γ)",
       "law (3.16): smallest distance of γ to ±(π/2)ρ_γ(t)", "holds if positive")
def _c_3_11b():
    res = _bounded(_fp().run_3_10)
    return {"margin [rad]": res.margins()["gamma"]["margin"]}, _v(_all_respected(res)), ""


@claim("3.11c/r-bound", 3, "Fig 3.11c", "section 3.4", "these bounds are fully satisfied (r)",
       "law (3.16): smallest distance of r to (-M_r ρ_r, ρ_r)", "holds if positive")
def _c_3_11c():
    res = _bounded(_fp().run_3_10)
    return {"margin [m]": res.margins()["r"]["margin"]}, _v(_all_respected(res)), ""


@claim("3.17/Vdot", 3, "(3.17)", "section 3.4", "Differentiating V ... we obtain (3.17) ≤ 0",
       "law (3.16) as printed, run of Fig 3.10: total increase of V (3.15), and the range of dV/dt minus (3.17)",
       "holds if V never increases and dV/dt matches (3.17) within 0.1; qualified if only the sign holds")
def _c_3_17():
    res = _fp().run_3_10()
    inc = m.total_increase(res.V)
    gap = np.gradient(res.V, res.t) - res.Vdot_claim
    g = float(np.max(np.abs(gap)))
    return {"total increase of V": inc, "largest |dV/dt - (3.17)|": g}, _v(inc < 1e-6, qualified=g >= 0.1), \
        ("V decreases on this run, but not at the claimed rate: the printed law does not give (3.17)" if g >= 0.1 else "")


@claim("P3.3/global", 3, "Prop. 3.3, law (3.16)", "section 3.4", "globally asymptotically driven to the posture ... r and γ respect the prescribed limits",
       _GLOBAL_MEASURE.format(n=GLOBAL_STARTS, s=GLOBAL_SEED), _GLOBAL_CRITERION)
def _c_p33():
    return _global("3.16")


@claim("3.12/initial-greater", 3, "Fig 3.12", "section 3.4", "the initial velocities are greater ... the original controller",
       "equal time to goal (pputils.figures.polar.equal_rate_gains_3_3): peak |v| and |ω| over the first 0.1 s, "
       "(3.3) tuned against (3.16)",
       "holds if both peaks are larger under (3.3)")
def _c_3_12i():
    o, p = _fp().run_3_12()
    n = {"|v| (3.3) [m/s]": m.peak_abs(o.t, o.v, 0, 0.1), "|v| (3.16) [m/s]": m.peak_abs(p.t, p.v, 0, 0.1),
         "|ω| (3.3) [rad/s]": m.peak_abs(o.t, o.omega, 0, 0.1), "|ω| (3.16) [rad/s]": m.peak_abs(p.t, p.omega, 0, 0.1)}
    ok = n["|v| (3.3) [m/s]"] > n["|v| (3.16) [m/s]"] and n["|ω| (3.3) [rad/s]"] > n["|ω| (3.16) [rad/s]"]
    ok_v = n["|v| (3.3) [m/s]"] > n["|v| (3.16) [m/s]"]
    return n, (HOLDS if ok else QUALIFIED if ok_v else FAILS), ""


@claim("3.12/better-distributed", 3, "Fig 3.12", "section 3.4", "inputs ... are smoother and better distributed over the time",
       "crest factor (peak / RMS) of v and of ω over [0, time to goal]: (3.16) against (3.3) tuned",
       "holds if (3.16) has the lower crest factor for both inputs; qualified if for one")
def _c_3_12d():
    o, p = _fp().run_3_12()
    T = ttg(p)
    n = {"v (3.16)": m.crest_factor(p.t, p.v, 0, T), "v (3.3)": m.crest_factor(o.t, o.v, 0, T),
         "ω (3.16)": m.crest_factor(p.t, p.omega, 0, T), "ω (3.3)": m.crest_factor(o.t, o.omega, 0, T)}
    bv, bw = n["v (3.16)"] < n["v (3.3)"], n["ω (3.16)"] < n["ω (3.3)"]
    verdict = HOLDS if bv and bw else QUALIFIED if bv or bw else FAILS
    note = "" if verdict != QUALIFIED else ("holds for v but not for ω" if bv else "holds for ω but not for v")
    return n, verdict, note


@claim("3.12/coords-smoother", 3, "Fig 3.12", "section 3.4", "the obtained inputs and co-ordinates evolutions are smoother",
       "equal time to goal (Fig 3.12): total variation of r, γ and δ over the run divided by |value at t = 0| "
       "(1 for a monotone decay to zero), (3.16) against (3.3) tuned",
       "holds if (3.16) has the smaller ratio for all three coordinates; qualified for two")
def _c_3_12c():
    o, p = _fp().run_3_12()
    n, wins = {}, 0
    for name in ("r", "gamma", "delta"):
        a, b = (total_variation(res.coords[name]) / abs(float(res.coords[name][0])) for res in (p, o))
        n[f"{name} (3.16)"], n[f"{name} (3.3)"] = a, b
        wins += int(a < b)
    return n, (HOLDS if wins == 3 else QUALIFIED if wins == 2 else FAILS), \
        ("" if wins in (0, 3) else f"smoother in {wins} of the 3 coordinates")


# ----------------------------------------------------------------------------- appendices A and C (analytic claims)

def a5_term(x, M: float):
    """1/ε - Jγ/ε² of (A.5), (C.11) with ε = T_b(x), x = γ/ρ, J = dε/dγ (ρ scales out: Jγ = x T_b'(x))."""
    from .. import performance as pf
    T = pf.T_b(x, M)
    return 1 / T - x * pf.dT(x, M) / T**2


#: points approaching γ = 0 at which the term of (A.5) is evaluated
A5_POINTS = (1e-2, 1e-3, 1e-4)


@claim("A.5/unbounded", 3, "(A.5), (C.11)", "appendix A; appendix C.2", "The only unbounded term ... (1/ε - Jγ/ε²)",
       "the term with ε = T_b(γ/ρ) (pputils.performance), M = 0.1, 0.5, 1, at γ/ρ = ±1e-2, ±1e-3, ±1e-4, "
       "approaching γ = 0 where γ converges",
       "holds if it grows as γ → 0 (|value at 1e-4| > 10 |value at 1e-2| + 1); fails if it has a limit there "
       "(the last two values within 1e-2 of each other on each side)")
def _c_a5():
    n, grows, limit = {}, False, True
    for Mv in (0.1, 0.5, 1.0):
        for sign in (1.0, -1.0):
            f = [float(a5_term(sign * x, Mv)) for x in A5_POINTS]
            grows = grows or abs(f[-1]) > 10 * abs(f[0]) + 1
            limit = limit and abs(f[-1] - f[-2]) < 1e-2
            if sign > 0:
                n[f"M = {Mv:g}, γ/ρ = {A5_POINTS[-1]:g}"] = f[-1]
    return n, (HOLDS if grows else FAILS if limit else QUALIFIED), \
        ("" if grows else "the term tends to a finite value as γ → 0; it grows only at the edges of the performance "
         "domain, which the transformation keeps γ away from" if limit else "neither grows nor settles on the points")


@claim("A.8/limit", 3, "(A.8)", "appendix A", "lim (tan γ̂ - γ̂)/tan² γ̂ = 0",
       "pputils.verification.symbolic.limit_A8 (sympy limit at 0)", "holds if the limit is 0")
def _c_a8():
    from ..verification.symbolic import limit_A8
    lim = limit_A8()
    return {"limit": str(lim)}, _v(lim == 0), ""


@claim("C.1/mu", 3, "(C.1)", "appendix C.1", "εJe ≥ με² with μ a positive constant",
       "pputils.verification.symbolic.mu_inequality: infimum of εJe/ε² over the performance domain at M = 0.1 "
       "(law (3.5), Fig 3.3), for T_b (the transformation of pputils) and T_a",
       "holds if positive for both; qualified if for T_b only; fails if not for T_b")
def _c_c1():
    from ..verification.symbolic import mu_inequality
    b, a = mu_inequality(0.1, "b"), mu_inequality(0.1, "a")
    ta = a["mu"] if a["holds"] else "none: εJe < 0 for {:.3g} < ê < {:.3g}".format(*a["negative_on"])
    return {"μ, T_b": b["mu"], "μ, T_a": ta}, (HOLDS if a["holds"] and b["holds"] else QUALIFIED if b["holds"] else FAILS), \
        ("the thesis does not say which transformation; the inequality needs T_b" if b["holds"] and not a["holds"] else "")


@claim("C.3/limits", 3, "(C.3)", "appendix C.1", "tend to zero and 1 respectively as γ → 0",
       "sympy limits at γ = 0 of the two factors printed in (C.3), -1/γ + 2cos²γ/γ - sinγcosγ/γ² and "
       "(2 sinγ cosγ - sin²γ)/γ², and of d/dγ (sin²γ/γ), the factor the second stands for",
       "holds if the printed factors tend to 0 and 1; qualified if the second does only once corrected")
def _c_c3():
    import sympy as sp
    g = sp.Symbol("gamma", real=True)
    s, c = sp.sin(g), sp.cos(g)
    first = sp.limit(-1 / g + 2 * c**2 / g - s * c / g**2, g, 0)
    printed = sp.limit((2 * s * c - s**2) / g**2, g, 0, "+")
    derived = sp.limit(sp.diff(s**2 / g, g), g, 0)
    ok = first == 0 and printed == 1
    return {"first factor": str(first), "second, as printed (γ → 0+)": str(printed), "d/dγ (sin²γ/γ)": str(derived)}, \
        (HOLDS if ok else QUALIFIED if first == 0 and derived == 1 else FAILS), \
        ("the printed second factor lacks a factor γ in its first term and diverges; d/dγ (sin²γ/γ) tends to 1"
         if not ok and first == 0 and derived == 1 else "")


@claim("C.4/sin-ratio", 3, "(C.4), (D.2)", "appendix C.4; appendix D.2", "lim sin γ / sin γ̂ = ρ(t)",
       "pputils.verification.symbolic.limit_sin_ratio (sympy limit at γ = 0, generic ρ > 0)",
       "holds if the limit is ρ")
def _c_c4():
    import sympy as sp
    from ..verification.symbolic import limit_sin_ratio
    lim = limit_sin_ratio()
    return {"limit": str(lim)}, _v(lim == sp.Symbol("rho", positive=True)), ""


@claim("C.5/bracket", 3, "(C.24), (D.5), (D.7)", "appendices C.5, D.2, D.3", "is bounded as γ̂ ≠ 0, and it tends to zero as γ̂ → 0",
       "sympy limit at γ = 0 of cos γ / sin γ̂ - (1/ρ) (sin γ / sin γ̂)(cos γ̂ / sin γ̂), γ̂ = γ/ρ, generic ρ > 0",
       "holds if the limit is 0")
def _c_c5():
    import sympy as sp
    g, rho = sp.Symbol("gamma", real=True), sp.Symbol("rho", positive=True)
    gh = g / rho
    lim = sp.limit(sp.cos(g) / sp.sin(gh) - sp.sin(g) * sp.cos(gh) / (rho * sp.sin(gh)**2), g, 0)
    return {"limit": str(lim)}, _v(lim == 0), ""


@functools.lru_cache(maxsize=None)
def _appendix_c() -> dict:
    from ..verification.symbolic import appendix_c_checks
    return appendix_c_checks()


@claim("C.8/Vdot", 3, "(C.8)", "appendix C.2", "With this control law we have V̇ = -k1 r² cos²γ - k2 ε²J² ≤ 0",
       "sympy: V' of (C.4) along (3.2) with law (C.6)-(C.7) minus (C.8), generic ρ(t) and T "
       "(pputils.verification.symbolic.appendix_c_checks)", "holds if the residual is zero")
def _c_c8():
    res = _appendix_c()["C.6"]
    return {"residual": str(res["residual"])}, _v(res["holds"]), ""


@claim("C.13/Vdot", 3, "(C.13)", "appendix C.2", "With this control law we have V̇ = ... - k3 δ² sin²γ ≤ 0",
       "sympy: V' of (C.4) along (3.2) with law (C.12) as printed minus (C.13), generic ρ(t) and T "
       "(pputils.verification.symbolic.appendix_c_checks)", "holds if the residual is zero")
def _c_c13():
    res = _appendix_c()["C.12"]
    return {"residual": str(res["residual"])}, _v(res["holds"]), \
        ("" if res["holds"] else "the printed ω̃ has k1 - k3 r² where k1 + k3 r² cancels the cross term (see the errata)")


#: settings of the run of law (C.6), which the thesis does not simulate: Fig 3.2's gains and Fig 3.8's envelope on γ, M = 1
C6_SETTINGS = {"k1": 1.0, "k2": 3.0, "rho0": math.pi / 2, "rho_inf": 0.1, "l": 2.0, "M": 1.0}


@functools.lru_cache(maxsize=None)
def law_c6():
    """Law (C.6)-(C.7) of appendix C.2 (prescribed performance on γ through T_b), as a :func:`pputils.custom_law`."""
    from .. import performance as pf
    from ..custom import custom_law

    def control(t, r, gamma, delta, p):
        rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
        eps, J = pf.T_b(gamma / rh, p["M"]), pf.jacobian(gamma / rh, rh, p["M"])
        v = p["k1"] * r * np.cos(gamma)
        w_tilde = p["k1"] / J * delta * pf.sincos_over(gamma) / pf.eps_over_e(gamma, rh, p["M"])   # (C.7)
        return v, p["k2"] * eps * J + pf.alpha(t, p["rho0"], p["rho_inf"], p["l"]) * gamma + np.sin(gamma) / r * v + w_tilde

    def bounds(t, p):
        rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
        return {"gamma": (-p["M"] * rh, rh)}

    return custom_law(control, params=C6_SETTINGS, bounds=bounds, t_final=30.0, key="C.6",
                      title="appendix C.2: prescribed performance on gamma (C.6)-(C.7)")


def run_c6():
    """Law (C.6) from (-1, -1, 0), 30 s (a bound crossing is returned, not raised)."""
    from ..simulation import simulate
    return simulate(law_c6(), _fp().Q0, dt=0.01, on_violation="return")


def settles_off_zero(res, name: str, last: float = 10.0) -> tuple[float, float]:
    """(|final value|, range over the last ``last`` s) of coordinate ``name``: a value that settles off zero
    has the first above the goal tolerance and the second small."""
    tw, xw = m.window(res.t, res.coords[name], float(res.t[-1]) - last, None)
    return abs(float(xw[-1])), float(np.ptp(xw))


@claim("C.2/delta-settles", 3, "(C.6)", "appendix C.2", "δ does not converge to zero but it settles on another value",
       "law (C.6)-(C.7) simulated from (-1, -1, 0) for 30 s (thesis gives no settings: k1 = 1, k2 = 3, "
       "ρ0 = π/2, ρ∞ = 0.1, L = 2, M = 1): final |δ| and the range of δ over the last 10 s",
       "holds if δ ends above 0.01 rad and varies by less than 1e-3 rad over the last 10 s")
def _c_c2():
    res = run_c6()
    final, spread = settles_off_zero(res, "delta")
    # two digits: the third sits on a rounding edge (1.7655e-05), and the CPU's floating-point paths tip it
    spread = float(f"{spread:.2g}")
    return {"final |δ| [rad]": final, "range of δ, last 10 s [rad]": spread, "final r [m]": float(res.r[-1])}, \
        _v(res.status != "violated" and final > 0.01 and spread < 1e-3), ""


# ============================================================================= chapter 4

_REFS = ("heating", "oscillator")


def _per_ref(ok: list[bool], n: dict, extra: str = "") -> tuple[dict, str, str]:
    """Verdict of a claim checked once per reference generator: all hold, some hold (qualified), none."""
    if all(ok):
        return n, HOLDS, extra
    if any(ok):
        good = [r for r, o in zip(_REFS, ok) if o]
        return n, QUALIFIED, f"holds with the {' and '.join(good)} reference only" + (f"; {extra}" if extra else "")
    return n, FAILS, extra


def _tv(law: str, ref: str):
    return _ftv().run(law, ref)


#: a lateral error above this, proven by a run for all later time (:mod:`pputils.verification.reach`),
#: refutes a claim of convergence to the goal: a tenth of the goal tolerance, far above the runs' integration error
RESIDUAL_TOL = 1e-3


def _proof(law: str) -> dict:
    from ..verification.reach import residual
    return residual(_tv(law, "oscillator"))


def _proof_note(law: str, proof: dict) -> str:
    if proof["bound"] <= RESIDUAL_TOL:
        return ""
    start = f"; from the start alone, {proof['a_priori']:.3g} m" if proof["a_priori"] > RESIDUAL_TOL else ""
    return (f"with the oscillator ({law}) never reaches the goal, for any run length: from t = {proof['t']:.0f} s "
            f"the reference's remaining motion can remove less lateral error than is left, which stays above "
            f"{proof['bound']:.3g} m{start}")


#: the heating runs that measure the rate of convergence (:func:`pputils.verification.reach.decay_exponent`)
HEATING_HORIZON = 400.0


def _heating_rate(law: str) -> tuple[dict, str]:
    """How fast the heating run converges: its decay exponent over a run of :data:`HEATING_HORIZON`
    seconds, and that no gains make it exponential."""
    from ..verification.reach import decay_exponent
    from ..verification.symbolic import lateral_linear_part
    d, linear = decay_exponent(_ftv().run(law, "heating", t_final=HEATING_HORIZON)), lateral_linear_part(law)
    span = f"{d['windows'][0][0]:g}-{2 * d['windows'][-1][0]:g} s"
    n = {f"heating: decay exponent p (peak error over [T, 2T] ~ T^-p, {span})": d["p"],
         "heating: the same over the last two windows": d["p_last"],
         "heating: 1 cm reached after, at that last pace [s]": d["t_tol"],
         "heating: linear part of e2' at the goal (sympy)": str(linear)}
    exp = "; no gains make it exponential: the lateral error's rate has no linear part at the goal" \
        if not any(linear) else ""
    when = float(f"{d['t_tol']:.2g}")   # an extrapolation: two significant digits
    return n, (f"with the heating function the error falls as a power of time, T^-{d['p']:.2f} over {span} "
               f"(T^-{d['p_last']:.2f} at the end), and at that last pace reaches 1 cm after about {when:,.0f} s{exp}")


def _guaranteed(law: str) -> tuple[dict, str, str]:
    """Convergence with both references: the heating run settles; the oscillator run settles and proves no residual.
    The note gives the heating run's rate, which is never exponential."""
    h, o, proof = _tv(law, "heating"), _tv(law, "oscillator"), _proof(law)
    n = {"heating: time to goal [s]": ttg(h), "oscillator: time to goal [s]": ttg(o),
         "oscillator: proven lateral error for all time [m]": proof["bound"]}
    rate, rate_note = _heating_rate(law)
    ok = [ttg(h) is not None, ttg(o) is not None and proof["bound"] <= RESIDUAL_TOL]
    return _per_ref(ok, n | rate, "; ".join(filter(None, (_proof_note(law, proof), rate_note))))


def iae(res, end: float) -> float:
    """Integral of the pose error over [0, end] (the run's final error held if it stopped earlier)."""
    t, e = res.t, res.goal_error
    keep = t <= end + 1e-12
    j = float(np.trapezoid(e[keep], t[keep]))
    return j + float(e[-1]) * max(0.0, end - float(t[-1]))


@claim("4.1/oscillating", 4, "Fig 4.1", "section 4.2", "The behavior ... driven by the time-varying control is intrinsically oscillating",
       "law (4.2), heating function, 60 s: direction reversals of v", "holds if v reverses at least 5 times")
def _c_4_1o():
    n = m.reversals(_tv("4.2", "heating").v)
    return {"reversals of v": n}, _v(n >= 5), ""


@claim("4.1/oscillating-cause", 4, "Fig 4.1", "section 4.2", "This is strictly related to the action of the heating function ... a modulated sine",
       "law (4.2), heating function, 60 s: reversals of v against the sign changes of sin t, the heating function's "
       "carrier, over the same run", "holds if the two counts differ by at most 2")
def _c_4_1c():
    r = _tv("4.2", "heating")
    nv, ns = m.reversals(r.v), m.reversals(np.sin(r.t))
    return {"reversals of v": nv, "sign changes of sin t": ns}, _v(abs(nv - ns) <= 2), ""


@claim("4.8/damping", 4, "(4.8)", "section 4.2", "k̄d < 2k̄N (strong damping condition)",
       "sympy discriminant of s² + k̄d s + k̄N² (pputils.verification.symbolic.oscillator_roots) at Fig 4.2's "
       "k̄d = 0.4, k̄N² = 2; sign changes of v_d in the run of Fig 4.2",
       "holds if the roots are real (no oscillation) when k̄d < 2k̄N; fails if they are complex")
def _c_4_8():
    from ..verification.symbolic import oscillator_roots
    disc = oscillator_roots()["discriminant"]
    r = _tv("4.2", "oscillator")
    val = float(disc.subs({s: (r.params["kd"] if s.name == "\\bar{k}_d" else math.sqrt(r.params["kn2"]))
                           for s in disc.free_symbols}))
    return {"discriminant": val, "sign changes of v_d": m.reversals(r.coords["vd"])}, _v(val >= 0), \
        ("k̄d < 2k̄N is the under-damped condition: the reference oscillates" if val < 0 else "")


@claim("4.2/shorter-transient", 4, "Fig 4.2", "section 4.2", "get a shorter transient ... convergence ... is faster",
       "law (4.2): largest pose error over the window [20, 30] s, oscillator (Fig 4.2) against heating (Fig 4.1); "
       "time to goal of each", "holds if the oscillator's windowed error is smaller and it settles within its run")
def _c_4_2f():
    o, h = _tv("4.2", "oscillator"), _tv("4.2", "heating")
    wo, wh = m.window_max(o.t, o.goal_error, 20, 30), m.window_max(h.t, h.goal_error, 20, 30)
    to = ttg(o)
    return {"oscillator, max error 20-30 s": wo, "heating, max error 20-30 s": wh, "oscillator time to goal [s]": to,
            "heating time to goal [s]": ttg(h)}, _v(wo < wh and to is not None), ""


@claim("4.2/higher-inputs", 4, "Fig 4.2", "section 4.2", "the required initial values for the input velocities are higher",
       "law (4.2): peak |v| and |ω| over the first 5 s, oscillator against heating",
       "holds if both are higher with the oscillator")
def _c_4_2i():
    o, h = _tv("4.2", "oscillator"), _tv("4.2", "heating")
    n = {"|v| oscillator": m.peak_abs(o.t, o.v, 0, 5), "|v| heating": m.peak_abs(h.t, h.v, 0, 5),
         "|ω| oscillator": m.peak_abs(o.t, o.omega, 0, 5), "|ω| heating": m.peak_abs(h.t, h.omega, 0, 5)}
    return n, _v(n["|v| oscillator"] > n["|v| heating"] and n["|ω| oscillator"] > n["|ω| heating"]), ""


@claim("4.2/settling-milder", 4, "Fig 4.2", "section 4.2", "settling maneuvers ... less noticeable with respect to the previous case",
       "law (4.2): reversals of v and largest |v| after t = 10 s, oscillator (to 30 s) against heating (to 30 s)",
       "holds if the oscillator has fewer reversals and a smaller |v| in [10, 30] s")
def _c_4_2m():
    o, h = _tv("4.2", "oscillator"), _tv("4.2", "heating")
    ro = m.reversals(m.window(o.t, o.v, 10, 30)[1])
    rh = m.reversals(m.window(h.t, h.v, 10, 30)[1])
    vo, vh = m.window_max(o.t, o.v, 10, 30), m.window_max(h.t, h.v, 10, 30)
    return {"reversals oscillator": ro, "reversals heating": rh, "max |v| oscillator": vo, "max |v| heating": vh}, \
        _v(ro < rh and vo < vh), ""


def settling_steps(res, near: float = 0.1) -> int:
    """Reversals of v after the robot first comes within ``near`` [m] of the goal position (0 if it never does)."""
    d = np.hypot(res.x - res.goal[0], res.y - res.goal[1])
    t0 = m.first_arrival(res.t, d, near)
    return 0 if t0 is None else m.reversals(m.window(res.t, res.v, t0, None)[1])


@claim("4.2/higher-gains", 4, "Fig 4.2", "section 4.2", "we have to use higher gains to achieve convergence",
       "law (4.2): the scheduled gain k1 = k3 = 2ζ√(b v_d²) of Fig 4.2 (peak over the run) and k̄2 = b, against the "
       "constant k1, k3 and k̄2 of Fig 4.1",
       "holds if the peak scheduled gain exceeds both constants and b exceeds k̄2 of Fig 4.1")
def _c_4_2g():
    o, h = _tv("4.2", "oscillator"), _tv("4.2", "heating")
    k = 2 * o.params["zeta"] * np.sqrt(o.params["b"]) * np.abs(o.coords["vd"])
    n = {"peak k1 = k3 (Fig 4.2)": float(np.max(k)), "k1, k3 (Fig 4.1)": f"{_fmt(h.params['k1'])}, {_fmt(h.params['k3'])}",
         "k̄2 = b (Fig 4.2)": o.params["b"], "k̄2 (Fig 4.1)": h.params["k2bar"]}
    return n, _v(np.max(k) > max(h.params["k1"], h.params["k3"]) and o.params["b"] > h.params["k2bar"]), ""


@claim("4.2/settling-maneuvers", 4, "Fig 4.2", "section 4.2", "The vehicle still needs some settling maneuvers nearby the desired position",
       "law (4.2), oscillator: reversals of v after the robot first comes within 0.1 m of the goal position",
       "holds if there is at least one")
def _c_4_2s():
    n = settling_steps(_tv("4.2", "oscillator"))
    return {"reversals within 0.1 m of the goal": n}, _v(n >= 1), ""


@claim("4.3/equivalent", 4, "Fig 4.3", "section 4.3", "in this case the behavior is equivalent to the original one",
       "heating function, 60 s: integral of the pose error over 60 s (IAE) and reversals of v, law (4.13) against (4.2)",
       "holds if the IAEs are within a factor 1.5 of each other; qualified within a factor 3")
def _c_4_3():
    a, b = _tv("4.13", "heating"), _tv("4.2", "heating")
    ia, ib = iae(a, 60), iae(b, 60)
    ratio = max(ia, ib) / min(ia, ib)
    return {"IAE (4.13)": ia, "IAE (4.2)": ib, "ratio": ratio, "reversals (4.13)": m.reversals(a.v),
            "reversals (4.2)": m.reversals(b.v)}, \
        (HOLDS if ratio <= 1.5 else QUALIFIED if ratio <= 3 else FAILS), \
        ("similar oscillating behaviour, but the error integral differs by this factor" if ratio > 1.5 else "")


@claim("4.4/guaranteed", 4, "Figs 4.3-4.4", "section 4.3", "The convergence of the Cartesian coordinates ... is guaranteed in both cases",
       "law (4.13): time to goal with each reference, and with the oscillator the lateral error the run proves "
       "for all later time (pputils.verification.reach.residual); with the heating function the rate of "
       f"convergence over {HEATING_HORIZON:g} s (pputils.verification.reach.decay_exponent)",
       "per reference: holds if the run settles and (oscillator) proves no lateral error above 1 mm for all time")
def _c_4_4g():
    return _guaranteed("4.13")


@claim("4.4/inputs-vanish", 4, "Figs 4.3-4.4", "section 4.3", "The velocity control inputs are bounded and vanish in short time",
       "law (4.13): vanish_time (|v|, |ω| < 0.05) with each reference, and the largest |v| over the last 10 s",
       "holds if the inputs vanish within the run with both references; qualified if with one")
def _c_4_4v():
    n, ok = {}, []
    for ref in _REFS:
        r = _tv("4.13", ref)
        tv = m.vanish_time(r.t, r.v, r.omega)
        n[f"{ref}: vanish after [s]"] = tv
        n[f"{ref}: max |v| last 10 s"] = m.tail_max(r.t, r.v)
        ok.append(tv is not None)
    return _per_ref(ok, n)


@claim("4.4/faster-oscillator", 4, "Fig 4.4", "section 4.3", "The convergence is faster in the case ... without heating function",
       "law (4.13): largest pose error over [20, 30] s and time to goal, oscillator against heating",
       "holds if the oscillator's windowed error is smaller")
def _c_4_4f():
    o, h = _tv("4.13", "oscillator"), _tv("4.13", "heating")
    wo, wh = m.window_max(o.t, o.goal_error, 20, 30), m.window_max(h.t, h.goal_error, 20, 30)
    return {"oscillator, max error 20-30 s": wo, "heating, max error 20-30 s": wh, "oscillator time to goal [s]": ttg(o),
            "heating time to goal [s]": ttg(h)}, _v(wo < wh), ""


@claim("4.7/faster-oscillator", 4, "Figs 4.6-4.7", "section 4.4", "in the second case a faster convergence is achieved",
       "law (4.17): IAE over 30 s and largest pose error over [20, 30] s, oscillator (Fig 4.7) against heating (Fig 4.6)",
       "holds if both are smaller with the oscillator; qualified if one is")
def _c_4_7f():
    o, h = _tv("4.17", "oscillator"), _tv("4.17", "heating")
    n = {"IAE 30 s oscillator": iae(o, 30), "IAE 30 s heating": iae(h, 30),
         "max error 20-30 s oscillator": m.window_max(o.t, o.goal_error, 20, 30),
         "max error 20-30 s heating": m.window_max(h.t, h.goal_error, 20, 30)}
    a = n["IAE 30 s oscillator"] < n["IAE 30 s heating"]
    b = n["max error 20-30 s oscillator"] < n["max error 20-30 s heating"]
    return n, (HOLDS if a and b else QUALIFIED if a or b else FAILS), \
        ("" if a and b else "faster by one measure only")


@claim("4.7/higher-inputs", 4, "Figs 4.6-4.7", "section 4.4", "the initial values of velocity inputs are higher",
       "law (4.17): peak |v| and |ω| over the first 5 s, oscillator against heating",
       "holds if both are higher with the oscillator; qualified if one is")
def _c_4_7i():
    o, h = _tv("4.17", "oscillator"), _tv("4.17", "heating")
    n = {"|v| oscillator": m.peak_abs(o.t, o.v, 0, 5), "|v| heating": m.peak_abs(h.t, h.v, 0, 5),
         "|ω| oscillator": m.peak_abs(o.t, o.omega, 0, 5), "|ω| heating": m.peak_abs(h.t, h.omega, 0, 5)}
    a, b = n["|v| oscillator"] > n["|v| heating"], n["|ω| oscillator"] > n["|ω| heating"]
    return n, (HOLDS if a and b else QUALIFIED if a or b else FAILS), ("" if a and b else "higher for one input only")


@claim("4.6/faster-than-first", 4, "Figs 4.6-4.7", "section 4.4", "The convergence in both cases is faster than in the very first ... controller",
       "IAE over 30 s of law (4.17) against law (4.2), with each reference",
       "holds if smaller with both references; qualified if with one")
def _c_4_6f():
    n, ok = {}, []
    for ref in _REFS:
        a, b = iae(_tv("4.17", ref), 30), iae(_tv("4.2", ref), 30)
        n[f"{ref}: IAE (4.17)"], n[f"{ref}: IAE (4.2)"] = a, b
        ok.append(a < b)
    return _per_ref(ok, n)


@claim("4.6/less-oscillating", 4, "Figs 4.6-4.7", "section 4.4", "the pronounced oscillating behavior is less evident",
       "heating function, 60 s, law (4.17) against (4.2), over the last 10 s: the largest pose error and the swing's "
       "amplitude (half the peak-to-peak of x); reversals of v shown, not judged: the reference sets their count",
       "holds if both the error and the amplitude are smaller under (4.17)")
def _c_4_6o():
    a, b = _tv("4.17", "heating"), _tv("4.2", "heating")
    n = {"last-10-s error (4.17)": m.tail_max(a.t, a.goal_error), "last-10-s error (4.2)": m.tail_max(b.t, b.goal_error),
         "amplitude of x (4.17)": m.tail_amplitude(a.t, a.x), "amplitude of x (4.2)": m.tail_amplitude(b.t, b.x),
         "reversals (4.17)": m.reversals(a.v), "reversals (4.2)": m.reversals(b.v)}
    return n, _v(n["last-10-s error (4.17)"] < n["last-10-s error (4.2)"]
                 and n["amplitude of x (4.17)"] < n["amplitude of x (4.2)"]), ""


@claim("4.7/best", 4, "Fig 4.7", "section 4.4", "The unicycle presents the best behavior under ... without the heating function",
       "IAE over 30 s of every chapter-4 figure run (Figs 4.1-4.4, 4.6, 4.7, 4.9, 4.10, 4.12, 4.13, caption gains)",
       "holds if (4.17) with the oscillator has the smallest IAE; qualified if it is within 1.5 times the smallest")
def _c_4_7b():
    ftv = _ftv()
    runs = {f"{law} {ref}": ftv.run(law, ref) for law in ("4.2", "4.13", "4.17", "4.20", "4.23") for ref in _REFS}
    j = {k: iae(r, 30) for k, r in runs.items()}
    best = min(j, key=j.get)
    mine = j["4.17 oscillator"]
    return {"IAE (4.17) oscillator": mine, "smallest IAE": j[best], "smallest is": best}, \
        (HOLDS if best == "4.17 oscillator" else QUALIFIED if mine <= 1.5 * j[best] else FAILS), \
        ("" if best == "4.17 oscillator" else f"{best} has the smallest error integral")


@claim("4.7/pretty-fast", 4, "Fig 4.7", "section 4.4", "the convergence is pretty fast",
       "law (4.17), oscillator (Fig 4.7), 30 s: time to goal, and the lateral error the run proves for all later time",
       "holds if it settles within 10 s; fails if a lateral error above 1 mm is proven for all time (no run length helps)")
def _c_4_7p():
    r, proof = _tv("4.17", "oscillator"), _proof("4.17")
    t = ttg(r)
    return {"time to goal [s]": t, "proven lateral error for all time [m]": proof["bound"]}, \
        (FAILS if proof["bound"] > RESIDUAL_TOL else _v(t is not None and t <= 10)), \
        "; ".join(filter(None, (_proof_note("4.17", proof), search.note("4.7"))))


@claim("4.7/natural", 4, "Fig 4.7", "section 4.4", "it is not affected by high oscillations, the achieved movement is quite natural",
       "law (4.17), oscillator (Fig 4.7): reversals of v and path length / straight-line distance",
       "holds if no reversal and the path is at most 1.3 times the straight line (the criterion of 3.2/natural)")
def _c_4_7n():
    r = _tv("4.17", "oscillator")
    rv, pr = m.reversals(r.v), m.path_ratio(r.x, r.y)
    return {"reversals": rv, "path / straight line": pr}, _v(rv == 0 and pr <= 1.3), ""


@claim("4.9/converge-heating", 4, "Fig 4.9", "section 4.4.1", "In both cases the convergence ... is guaranteed",
       "law (4.20), heating function, 60 s: time to goal and largest pose error over the last 10 s; "
       f"the rate of convergence over {HEATING_HORIZON:g} s (pputils.verification.reach.decay_exponent)",
       "holds if it settles within the run; qualified if the last-10-s error is below 0.1")
def _c_4_9c():
    r, (rate, rate_note) = _tv("4.20", "heating"), _heating_rate("4.20")
    t, tail = ttg(r), m.tail_max(r.t, r.goal_error)
    return {"time to goal [s]": t, "max error last 10 s": tail} | rate, \
        (HOLDS if t is not None else QUALIFIED if tail < 0.1 else FAILS), \
        "; ".join(filter(None, ("close to the goal but still oscillating at 60 s" if t is None and tail < 0.1 else "",
                                rate_note)))


@claim("4.10/converge-oscillator", 4, "Fig 4.10", "section 4.4.1", "In both cases the convergence ... is guaranteed",
       "law (4.20), oscillator, caption gains (kd = 0.2ρ̄, kn2 = 0.4ρ̄), 60 s: time to goal and largest pose error over the last 10 s",
       "holds if it settles within the run; qualified if the last-10-s error is below 0.1; fails if the run proves "
       "a lateral error above 1 mm for all later time (pputils.verification.reach.residual)")
def _c_4_10c():
    r, proof = _tv("4.20", "oscillator"), _proof("4.20")
    t, tail = ttg(r), m.tail_max(r.t, r.goal_error)
    return {"time to goal [s]": t, "max error last 10 s": tail, "proven lateral error for all time [m]": proof["bound"]}, \
        (FAILS if proof["bound"] > RESIDUAL_TOL else HOLDS if t is not None else QUALIFIED if tail < 0.1 else FAILS), \
        "; ".join(filter(None, (_proof_note("4.20", proof), search.note("4.10"))))


@claim("4.9/inputs-vanish", 4, "Figs 4.9-4.10", "section 4.4.1", "the control inputs vanish and are bounded",
       "law (4.20): largest |v| and |ω| over the last 10 s, each reference",
       "holds if both are below 0.05 with both references; qualified with one")
def _c_4_9v():
    n, ok = {}, []
    for ref in _REFS:
        r = _tv("4.20", ref)
        a, b = m.tail_max(r.t, r.v), m.tail_max(r.t, r.omega)
        n[f"{ref}: |v| last 10 s"], n[f"{ref}: |ω| last 10 s"] = a, b
        ok.append(a < 0.05 and b < 0.05)
    return _per_ref(ok, n)


@claim("4.9/steer-higher", 4, "Figs 4.9-4.10", "section 4.4.1", "The initial steering velocity values are higher compared to the unbounded case",
       "peak |ω| over the first 5 s, law (4.20) against law (4.17) (barrier ±π/2, no ρ̄), each reference",
       "holds if higher with both references; qualified with one")
def _c_4_9w():
    n, ok = {}, []
    for ref in _REFS:
        a, b = _tv("4.20", ref), _tv("4.17", ref)
        pa, pb = m.peak_abs(a.t, a.omega, 0, 5), m.peak_abs(b.t, b.omega, 0, 5)
        n[f"{ref}: (4.20)"], n[f"{ref}: (4.17)"] = pa, pb
        ok.append(pa > pb)
    return _per_ref(ok, n)


@claim("4.9/lower-amplitude", 4, "Figs 4.9-4.10", "section 4.4.1", "The bounded term presents now lower oscillating amplitude",
       "largest |e3| after t = 2 s, law (4.20) against (4.17), each reference",
       "holds if smaller with both references; qualified with one")
def _c_4_9a():
    n, ok = {}, []
    for ref in _REFS:
        a, b = _tv("4.20", ref), _tv("4.17", ref)
        end = min(float(a.t[-1]), float(b.t[-1]))
        pa, pb = m.window_max(a.t, a.e3, 2, end), m.window_max(b.t, b.e3, 2, end)
        n[f"{ref}: (4.20) [rad]"], n[f"{ref}: (4.17) [rad]"] = pa, pb
        ok.append(pa < pb)
    return _per_ref(ok, n)


@claim("4.9/not-faster", 4, "Figs 4.9-4.10", "section 4.4.1", "the convergence is not faster than ... without the constant ρ̄",
       "IAE over 30 s, law (4.20) against (4.17), each reference",
       "holds if (4.20) is not smaller with either reference; qualified if with one")
def _c_4_9n():
    n, ok = {}, []
    for ref in _REFS:
        a, b = iae(_tv("4.20", ref), 30), iae(_tv("4.17", ref), 30)
        n[f"{ref}: IAE (4.20)"], n[f"{ref}: IAE (4.17)"] = a, b
        ok.append(a >= b)
    return _per_ref(ok, n)


@claim("4.20/u2-bounded", 4, "(4.20)", "section 4.4.1; appendix D.2", "Note that u2 is bounded and well defined",
       "sympy limit of sin e3 / sin ê3 at e3 = 0 (pputils.verification.symbolic.limit_sin_ratio, ρ = ρ̄), the only "
       "0/0 factor of u2; largest |ω| of the runs of Figs 4.9-4.10",
       "holds if the limit is finite (ρ̄)")
def _c_4_20u():
    import sympy as sp
    from ..verification.symbolic import limit_sin_ratio
    lim = limit_sin_ratio()
    n = {"limit": str(lim).replace("rho", "ρ̄")}
    for ref in _REFS:
        r = _tv("4.20", ref)
        n[f"{ref}: peak |ω| [rad/s]"] = m.peak_abs(r.t, r.omega)
    return n, _v(lim == sp.Symbol("rho", positive=True)), ""


def _r423():
    ftv = _ftv()
    return {(ref, s): ftv.run_4_23(ref, s) for ref in _REFS for s in ("caption", "text")}


@claim("4.12/faster", 4, "Figs 4.12-4.13", "section 4.4.2", "the convergence is achieved faster than in the previous attempts",
       "IAE over 30 s of law (4.23) (caption gains) against (4.17) and (4.20), each reference",
       "holds if (4.23) is the smallest with both references; qualified with one")
def _c_4_12f():
    r = _r423()
    n, ok = {}, []
    for ref in _REFS:
        a = iae(r[(ref, "caption")], 30)
        others = {law: iae(_tv(law, ref), 30) for law in ("4.17", "4.20")}
        n[f"{ref}: (4.23)"] = a
        n.update({f"{ref}: ({k})": v for k, v in others.items()})
        ok.append(a < min(others.values()))
    return _per_ref(ok, n)


@claim("4.12/settles", 4, "Figs 4.12-4.13", "section 4.4.2", "The vehicle performs more natural maneuvers for parking",
       "law (4.23), caption and text gains: time to goal and largest pose error over the last 10 s of each run",
       "holds if a run with either gain set settles; qualified if its last-10-s error is below 0.05")
def _c_4_12s():
    r = _r423()
    n, best = {}, math.inf
    settled = False
    for (ref, s), res in r.items():
        t, tail = ttg(res), m.tail_max(res.t, res.goal_error)
        n[f"{ref}, {s}: last-10-s error"] = tail
        settled = settled or t is not None
        best = min(best, tail)
    return n, (HOLDS if settled else QUALIFIED if best < 0.05 else FAILS), \
        f"no run settles; {search.note('4.12')}; {search.note('4.13')}" if not settled else ""


@claim("4.12/inputs", 4, "Figs 4.12-4.13", "section 4.4.2", "controller inputs are initially high, and then they vanish remaining bounded",
       "law (4.23), caption gains: peak |v| and |ω| in the first 2 s against the largest over the last 10 s",
       "holds if the late inputs are below 0.05 (and below 5 % of the initial peaks) with both references; "
       "qualified with one")
def _c_4_12i():
    r = _r423()
    n, ok = {}, []
    for ref in _REFS:
        res = r[(ref, "caption")]
        first = max(m.peak_abs(res.t, res.v, 0, 2), m.peak_abs(res.t, res.omega, 0, 2))
        late = max(m.tail_max(res.t, res.v), m.tail_max(res.t, res.omega))
        n[f"{ref}: first 2 s"], n[f"{ref}: last 10 s"] = first, late
        ok.append(late < min(0.05, 0.05 * first))
    return _per_ref(ok, n)


@claim("4.12/amplitude-higher", 4, "Figs 4.12-4.13", "section 4.4.2", "even if the oscillating amplitude is slightly higher",
       "largest |e3| after t = 2 s (the measure of 4.9/lower-amplitude), law (4.23) caption gains against (4.17) and (4.20), "
       "each reference",
       "per reference: higher than both and at most twice the larger (slightly); holds with both references, qualified with one")
def _c_4_12a():
    n, ok = {}, []
    for ref in _REFS:
        runs = {law: _tv(law, ref) for law in ("4.23", "4.17", "4.20")}
        end = min(float(r.t[-1]) for r in runs.values())
        amp = {law: m.window_max(r.t, r.e3, 2, end) for law, r in runs.items()}
        n.update({f"{ref}: ({law}) [rad]": v for law, v in amp.items()})
        prev = max(amp["4.17"], amp["4.20"])
        ok.append(prev < amp["4.23"] <= 2 * prev)
    return _per_ref(ok, n, "" if any(ok) else "the thesis does not say which amplitude; (4.23) keeps the bounded term "
                    "e3 far smaller than (4.17) and (4.20) do")


@claim("4.12/settling-steps", 4, "Figs 4.12-4.13", "section 4.4.2", "even if it still requires some settling steps",
       "law (4.23), caption gains: reversals of v after the robot first comes within 0.1 m of the goal position, each reference",
       "holds if at least one with both references; qualified with one")
def _c_4_12st():
    n = {f"{ref}: reversals within 0.1 m": settling_steps(_tv("4.23", ref)) for ref in _REFS}
    return _per_ref([v >= 1 for v in n.values()], n)


@claim("4.15/e3-much-faster", 4, "Fig 4.15", "section 4.4.3", "the convergence achieved by mean of time-varying bounds is much faster",
       "tuned gains (pputils.figures.tuning): settling of |e3| below 0.05 and 0.01 rad, (4.23) against (4.17), (4.20), each reference",
       "holds if (4.23) settles first at both levels with both references; qualified if at 0.05 with both")
def _c_4_15f():
    from ..figures import tuning
    ftv = _ftv()
    n, at5, at1 = {}, [], []
    for ref in _REFS:
        runs = {law: ftv.run(law, ref, **tuning.tuned(law, ref)) for law in ftv.BOUNDED}
        s5 = {k: coord_settling(r, "e3", 0.05) for k, r in runs.items()}
        s1 = {k: coord_settling(r, "e3", 0.01) for k, r in runs.items()}
        n[f"{ref}: (4.23) < 0.05 [s]"] = s5["4.23"]
        n[f"{ref}: others < 0.05 [s]"] = min(v for k, v in s5.items() if k != "4.23" and v is not None)
        n[f"{ref}: (4.23) < 0.01 [s]"] = s1["4.23"]
        n[f"{ref}: others < 0.01 [s]"] = min(v for k, v in s1.items() if k != "4.23" and v is not None)
        at5.append(s5["4.23"] is not None and s5["4.23"] < n[f"{ref}: others < 0.05 [s]"])
        at1.append(s1["4.23"] is not None and s1["4.23"] < n[f"{ref}: others < 0.01 [s]"])
    return n, (HOLDS if all(at5) and all(at1) else QUALIFIED if all(at5) else FAILS), \
        ("much faster to 0.05 rad; with the heating function a residual oscillation makes it the slowest to 0.01 rad"
         if all(at5) and not all(at1) else "")


@claim("4.15/barrier", 4, "Fig 4.15", "section 4.4.3", "this part of Lyapunov function converges to zero and also has a fast dynamics",
       "tuned gains: largest barrier term -ln cos(ê3) over the last 10 s of each of the six runs",
       "holds if all six are below 1e-3")
def _c_4_15b():
    from ..figures import tuning
    ftv = _ftv()
    worst = 0.0
    name = ""
    for ref in _REFS:
        for law in ftv.BOUNDED:
            r = ftv.run(law, ref, **tuning.tuned(law, ref))
            bound = r.bounds["e3"][1] / (np.pi / 2)
            b = -np.log(np.cos(r.e3 / bound))
            tail = m.tail_max(r.t, b)
            if tail > worst:
                worst, name = tail, f"{law} {ref}"
    return {"largest last-10-s value": worst, "of run": name}, _v(worst < 1e-3), ""


@claim("4.15/oscillator-better", 4, "Fig 4.15", "section 4.4.3", "better results in the second case ... speed ... and oscillating amplitude",
       "tuned gains: settling of |e3| below 0.01 rad and largest |e3| after 5 s, oscillator against heating, for each bounded law",
       "holds if the oscillator wins both measures for all three laws; qualified if for most comparisons")
def _c_4_15o():
    from ..figures import tuning
    ftv = _ftv()
    n, wins, total = {}, 0, 0
    for law in ftv.BOUNDED:
        h = ftv.run(law, "heating", **tuning.tuned(law, "heating"))
        o = ftv.run(law, "oscillator", **tuning.tuned(law, "oscillator"))
        sh, so = coord_settling(h, "e3"), coord_settling(o, "e3")
        ah, ao = m.window_max(h.t, h.e3, 5, 30), m.window_max(o.t, o.e3, 5, 30)
        n[f"{law}: settle h/o [s]"] = f"{_fmt(sh)} / {_fmt(so)}"
        wins += int(so is not None and (sh is None or so < sh)) + int(ao < ah)
        total += 2
    n["comparisons won by the oscillator"] = f"{wins} of {total}"
    return n, (HOLDS if wins == total else QUALIFIED if wins > total / 2 else FAILS), \
        ("" if wins == total else "the oscillator is not better in every comparison")


@claim("4.16/bound", 4, "Fig 4.16", "section 4.4.3", "this bounds are fully satisfied",
       "law (4.23), oscillator, caption and text gains: smallest distance of e3 to ±(π/2)ρ(t)",
       "holds if positive for both")
def _c_4_16():
    r = _bounded(_r423)
    a, b = r[("oscillator", "caption")], r[("oscillator", "text")]
    return {"margin caption [rad]": a.margins()["e3"]["margin"], "margin text [rad]": b.margins()["e3"]["margin"]}, \
        _v(_all_respected(a) and _all_respected(b)), ""


@claim("4.x/bounds", 4, "Figs 4.6-4.13", "sections 4.4-4.4.2", "the error component e3 respects the prescribed limits",
       "smallest distance of e3 to its bound in every bounded chapter-4 figure run (4.17, 4.20, 4.23 caption gains, both references)",
       "holds if all are positive")
def _c_4_x():
    n, ok = {}, True
    for law in ("4.17", "4.20", "4.23"):
        for ref in _REFS:
            r = _bounded(_tv, law, ref)
            n[f"{law} {ref}"] = r.margins()["e3"]["margin"]
            ok = ok and _all_respected(r)
    return n, _v(ok), ""


@claim("4.x/Vdot", 4, "(4.7), (4.14), (4.18), (4.21), (4.24)", "chapter 4", "V̇ ≤ 0 (each law's Lyapunov function is non-increasing)",
       "total increase of V between samples along each chapter-4 figure run (10 runs)",
       "holds if every total increase is below 1e-6")
def _c_4_vdot():
    worst, name = 0.0, ""
    for law in ("4.2", "4.13", "4.17", "4.20", "4.23"):
        for ref in _REFS:
            inc = m.total_increase(_tv(law, ref).V)
            if inc >= worst:
                worst, name = inc, f"{law} {ref}"
    if worst < ROUND_OFF:  # which run holds the largest round-off is itself round-off
        name = f"none above {ROUND_OFF:.0e} (round-off)"
    return {"largest total increase": worst, "of run": name}, _v(worst < 1e-6), ""


# ============================================================================= chapter 5

def _turtle(law: str):
    return _ros().turtle_run(law)


def turtle_path_gap(law: str) -> tuple[float, float]:
    """Largest distance [m] between the turtlesim path of ``law`` (chapter-5 run) and the continuous
    simulation (:func:`pputils.simulate`) from the same start to the same goal, and the initial distance."""
    from ..simulation import simulate
    ros = _ros()
    log = _turtle(law)
    res = simulate(law, (float(log.x[0]), float(log.y[0]), float(log.theta[0])), goal=ros.GOAL,
                   t_final=float(log.t[-1]), dt=0.004)
    tt = log.t[log.t <= res.t[-1]]
    d = np.hypot(np.interp(tt, res.t, res.x) - log.x[: tt.size], np.interp(tt, res.t, res.y) - log.y[: tt.size])
    return float(d.max()), math.hypot(ros.GOAL[0] - log.x[0], ros.GOAL[1] - log.y[0])


def turtle_ttg(log, tol: float = m.GOAL_TOL):
    """The book's time to goal of a turtlesim log (settling of the pose error below ``tol``)."""
    return m.settling_time(log.t, log.error(), tol)


@claim("5.3/converge", 5, "Fig 5.3", "section 5.2", "we implement the standard control law with polar coordinates",
       "turtlesim replica, law (3.3), 62.5 Hz, 12 s: time to goal (pose error settles below 0.01)",
       "holds if the turtle settles at the goal pose")
def _c_5_3():
    log = _turtle("3.3")
    t = turtle_ttg(log)
    return {"time to goal [s]": t, "final error": float(log.error()[-1])}, _v(t is not None), ""


@claim("5.4/fits-matlab", 5, "Fig 5.4", "section 5.2", "The movement ... fit with that one obtained with Matlab simulations",
       "law (3.5) from the turtle's start to (9, 9, 0): largest distance between the turtlesim path (62.5 Hz) and "
       "the continuous simulation (pputils.simulate) over the turtle's run",
       "holds if below 5 % of the initial distance; qualified if below 20 %")
def _c_5_4():
    dmax, r0 = turtle_path_gap("3.5")
    return {"largest distance [m]": dmax, "initial distance [m]": r0, "share": dmax / r0}, \
        (HOLDS if dmax < 0.05 * r0 else QUALIFIED if dmax < 0.2 * r0 else FAILS), \
        ("same shape; holding each command for a 16 ms step shifts the path" if dmax >= 0.05 * r0 else "")


@claim("5.5/converge", 5, "Fig 5.5", "section 5.2", "controller that guarantees prescribed bounds on the orientation",
       "turtlesim, law (3.13c) (numbered figure) and (3.13) as printed, 15 s: time to goal and final heading error",
       "holds if (3.13c) settles at the goal pose; the printed law's result is reported")
def _c_5_5():
    c, p = _turtle("3.13c"), _turtle("3.13")
    tc = turtle_ttg(c)
    return {"(3.13c) time to goal [s]": tc, "(3.13) time to goal [s]": turtle_ttg(p),
            "(3.13) final |θ - θd| [rad]": abs(float(p.theta[-1]))}, _v(tc is not None), \
        ("the printed law leaves the heading off" if turtle_ttg(p) is None else "")


@claim("5.6/much-faster", 5, "Fig 5.6", "section 5.2", "the convergence to the desired posture is much faster than in the previous simulations",
       "turtlesim, 62.5 Hz: time to goal of (3.16) against (3.3), (3.5), (3.13c); first arrival of the position "
       "within 0.01 m as a second measure",
       "holds if (3.16) settles at the goal pose first; qualified if only its position arrives first")
def _c_5_6():
    logs = {k: _turtle(k) for k in ("3.16", "3.3", "3.5", "3.13c")}
    t = {k: turtle_ttg(v) for k, v in logs.items()}
    pos = {k: m.first_arrival(v.t, np.hypot(v.x - 9.0, v.y - 9.0), 0.01) for k, v in logs.items()}
    others = [v for k, v in t.items() if k != "3.16" and v is not None]
    ok = t["3.16"] is not None and all(t["3.16"] < v for v in others)
    pos_first = pos["3.16"] is not None and all(pos["3.16"] < v for k, v in pos.items() if k != "3.16" and v is not None)
    return {"(3.16) time to goal [s]": t["3.16"], "fastest other [s]": min(others) if others else None,
            "(3.16) position arrival [s]": pos["3.16"], "(3.16) final |θ| [rad]": abs(float(logs["3.16"].theta[-1]))}, \
        (HOLDS if ok else QUALIFIED if pos_first else FAILS), \
        (f"the position arrives first, but the heading does not settle; {search.note('5.6')}" if not ok and pos_first else "")


@claim("5.x/bounds", 5, "Figs 5.4-5.6", "section 5.2", "guarantees prescribed performance on the radial coordinate",
       "turtlesim at 62.5 Hz: first logged pose outside a bound, for (3.5), (3.13), (3.13c), (3.16), (3.16c)",
       "holds if no bound breaks")
def _c_5_x():
    n, ok = {}, True
    for law in ("3.5", "3.13", "3.13c", "3.16", "3.16c"):
        log = _turtle(law)
        n[law] = "broke" if log.bound_break else _min_margin(log.margins)
        ok = ok and log.bound_break is None
    return n, _v(ok), ""


# ============================================================================= chapter 6

@claim("6/best-law", 6, "chapter 6", "chapter 6", "The best performing presented control law ... bind both the position and the orientation",
       "time to goal of every chapter-3 polar law at its figure settings (3.3, 3.5, 3.9, 3.13c, 3.16) and of the "
       "chapter-4 figure runs", "holds if (3.16) has the shortest time to goal")
def _c_6_best():
    runs = _chapter3_runs()
    t = {k: ttg(r) for k, r in runs.items()}
    t["3.16"] = ttg(_fp().run_3_10())
    for law in ("4.2", "4.13", "4.17", "4.20", "4.23"):
        for ref in _REFS:
            t[f"{law} {ref}"] = ttg(_tv(law, ref))
    valid = {k: v for k, v in t.items() if v is not None}
    best = min(valid, key=valid.get)
    second = sorted(valid.values())[1]
    return {"(3.16) [s]": t["3.16"], "next best [s]": second}, _v(best == "3.16"), ""


@claim("6/natural-path", 6, "chapter 6", "chapter 6", "The resulting vehicle path is very natural and convergence is quite fast",
       "law (3.16), Fig 3.10: reversals of v, path length / straight line, time to goal",
       "holds if no reversal, path at most 1.3 times the straight line and time to goal under 1 s")
def _c_6_nat():
    res = _fp().run_3_10()
    rv, pr, t = m.reversals(res.v), m.path_ratio(res.x, res.y), ttg(res)
    return {"reversals": rv, "path / straight line": pr, "time to goal [s]": t}, \
        _v(rv == 0 and pr <= 1.3 and t is not None and t < 1.0), ""


@claim("6/limits", 6, "(3.16)", "chapter 6", "the polar coordinates r and γ are guaranteed to respect the predefined limits",
       "law (3.16): smallest distance of r and γ to their bounds on the run of Fig 3.10, and bound crossings from the "
       "seeded starts of P3.3/global",
       "holds if no bound is crossed")
def _c_6_lim():
    res = _bounded(_fp().run_3_10)
    crossed = int(sum(v.sum() for v in _global_batch("3.16")["violated"].values()))
    mg = res.margins()
    return {"margin r [m]": mg["r"]["margin"], "margin γ [rad]": mg["gamma"]["margin"],
            f"crossings from {GLOBAL_STARTS} starts": crossed}, _v(_all_respected(res) and crossed == 0), ""


@claim("6/tv-slow", 6, "chapter 4 (conclusion)", "chapter 6", "Time-varying controllers ... exhibit a rather slow final convergence",
       "time to goal of the ten chapter-4 figure runs",
       "holds if none settles within 10 s")
def _c_6_slow():
    times = {f"{law} {ref}": ttg(_tv(law, ref)) for law in ("4.2", "4.13", "4.17", "4.20", "4.23") for ref in _REFS}
    settled = [v for v in times.values() if v is not None]
    return {"runs that settle": len(settled), "earliest [s]": min(settled) if settled else None}, \
        _v(all(v > 10 for v in settled)), ""


#: the gains of (4.17) scaled together for 6/gains-critical
GAIN_SCALES = (0.5, 2.0)


@claim("6/gains-critical", 6, "chapter 4 (conclusion)", "chapter 6", "The dependence of the convergence rate on the available gains is critical",
       "law (4.17), each reference: IAE over 30 s at the figure's gains and with k1, k2, k3 all halved and all doubled",
       "per reference: a factor 2 in the gains changes the IAE by more than a factor 2 (more than in proportion); "
       "holds with both references, qualified with one")
def _c_6_gains():
    ftv = _ftv()
    n, ok = {}, []
    for ref in _REFS:
        base = _tv("4.17", ref)
        j0 = iae(base, 30)
        ratios = []
        for s in GAIN_SCALES:
            j = iae(ftv.run("4.17", ref, **{k: s * base.params[k] for k in ("k1", "k2", "k3")}), 30)
            n[f"{ref}: IAE gains x{s:g} / figure"] = j / j0
            ratios.append(max(j / j0, j0 / j))
        ok.append(max(ratios) > 2)
    return _per_ref(ok, n)


@claim("6/tv-oscillatory", 6, "chapter 4 (conclusion)", "chapter 6", "The oscillatory behavior of the vehicle is an intrinsic characteristic",
       "reversals of v in the ten chapter-4 figure runs", "holds if every run reverses at least twice")
def _c_6_osc():
    n = {f"{law} {ref}": m.reversals(_tv(law, ref).v) for law in ("4.2", "4.13", "4.17", "4.20", "4.23") for ref in _REFS}
    low = min(n.values())
    return {"fewest reversals": low, "most reversals": max(n.values())}, _v(low >= 2), ""
