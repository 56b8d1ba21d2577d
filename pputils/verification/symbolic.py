"""Symbolic verification of the Lyapunov claims of the thesis (sympy).

For every law of :data:`pputils.LAWS` this module

1. derives the closed loop *from the kinematics*: the polar model (3.2) from the
   unicycle (2.1) and the change of variables (3.1), the error dynamics of chapter 4
   by differentiating the rotated error (definition below (4.2)) along (2.1) with a
   reference that moves like a unicycle, and the double integrator of section 2.3
   from (2.1) with the integrator on v;
2. writes the law *as printed* in the thesis (an independent transcription, not a
   call of the numpy code);
3. computes V' = dV/dt + grad V . f and the residual V' - (claimed V');
4. decides whether the residual is zero, first with sympy (``expand``/``simplify``),
   and where that does not give 0, by evaluating it at many seeded random points of
   the feasible domain;
5. evaluates the transcribed law, V and the claim at the same points and compares
   them with :mod:`pputils.laws`, so that the package matches the transcription.

The performance functions rho(t) and the transformations T are *generic* sympy
functions: a claim that holds, holds for every smooth positive rho(t) and every
differentiable T, not only for the exponential rho and T_b used in the simulations.
After differentiation they are replaced by plain symbols (rho, alpha = -rho'/rho,
alpha' , eps = T(e/rho), J = T'(e/rho)/rho), which is the notation of the thesis.

The instrumental results of section 2.2 and appendices A, C (limits, the inequality
eps J e >= mu eps^2) are at the end of the module.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import sympy as sp
from scipy.optimize import minimize_scalar

__all__ = ["LyapunovCheck", "lyapunov_check", "check_all", "CHECK_KEYS", "expected_residual", "residual_matches",
           "derive_polar_kinematics", "derive_tracking_error_dynamics", "derive_dfl_linearization",
           "eps_over_e_limit", "mu_inequality", "limit_A8", "limit_sin_ratio", "check_2_15_2_16",
           "mu_series_at_zero", "oscillator_roots", "appendix_c_checks", "check_table", "ROUND_OFF",
           "lateral_linear_part"]

N_POINTS = 1000   #: random points per numeric check
SEED = 20130601   #: seed of the numeric checks
REL_TOL = 1e-9    #: a residual below REL_TOL * (1 + |V'| + |claim|) at every point counts as zero
#: numbers below this are round-off, whose digits depend on the CPU: :func:`check_table` prints "< 1e-12"
ROUND_OFF = 1e-12

# ----------------------------------------------------------------------------- symbols

t = sp.Symbol("t", nonnegative=True)
r = sp.Symbol("r", positive=True)
g, d = sp.symbols("gamma delta", real=True)
e1, e2, e3 = sp.symbols("e1 e2 e3", real=True)
ex, ey, dex, dey = sp.symbols("e_x e_y \\dot{e}_x \\dot{e}_y", real=True)
vd, wd = sp.symbols("v_d omega_d", real=True)
v_s, w_s = sp.symbols("v omega", real=True)
k1, k2, k3 = sp.symbols("k1 k2 k3", positive=True)
k2bar = sp.Symbol("\\bar{k}_2", positive=True)
kp1, kp2, kd1, kd2, ke1, ke2 = sp.symbols("k_p1 k_p2 k_d1 k_d2 k_eps1 k_eps2", positive=True)
rho_bar = sp.Symbol("\\bar{\\rho}", positive=True)
M = sp.Symbol("M", positive=True)


@dataclass(frozen=True)
class _Perf:
    """A generic performance function rho(t) and its plain symbols (rho, alpha, alpha')."""

    name: str

    @property
    def f(self) -> sp.Expr:
        return sp.Function(f"rho{self.name}", positive=True)(t)

    @property
    def alpha(self) -> sp.Expr:
        """alpha = -rho'/rho (below (2.5)), as a function of t."""
        return -sp.diff(self.f, t) / self.f

    def plain(self) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
        sub = f"_{self.name[1:]}" if self.name else ""
        return (sp.Symbol(f"rho{sub}", positive=True), sp.Symbol(f"alpha{sub}", positive=True),
                sp.Symbol(f"\\dot{{\\alpha}}{sub}", real=True))


@dataclass(frozen=True)
class _Transform:
    """A generic error transformation eps = T(e/rho) (2.4) and its Jacobian J = T'(e/rho)/rho (2.5)."""

    name: str
    perf: _Perf

    @property
    def T(self):
        return sp.Function(f"T_{self.name}")

    def eps(self, e: sp.Expr) -> sp.Expr:
        return self.T(e / self.perf.f)

    def J(self, e: sp.Expr) -> sp.Expr:
        x = sp.Dummy("x")
        return sp.diff(self.T(x), x).subs(x, e / self.perf.f) / self.perf.f

    def plain(self) -> tuple[sp.Symbol, sp.Symbol]:
        return sp.Symbol(f"varepsilon_{self.name}", real=True), sp.Symbol(f"J_{self.name}", positive=True)


PERF, PERF_R, PERF_G = _Perf(""), _Perf("_r"), _Perf("_g")


def _to_plain(expr: sp.Expr, perfs, transforms) -> sp.Expr:
    """Replace rho(t), its derivatives, T(.) and T'(.) by the plain symbols of the thesis.

    rho' = -alpha rho and rho'' = rho (alpha^2 - alpha') follow from alpha = -rho'/rho.
    """
    expr = sp.sympify(expr).doit()
    rules = {}
    for s in expr.atoms(sp.Subs):
        for tr in transforms:
            if isinstance(s.expr, sp.Derivative) and s.expr.expr.func == tr.T:
                rules[s] = tr.plain()[1] * tr.perf.plain()[0]
    expr = expr.xreplace(rules)
    for tr in transforms:
        expr = expr.replace(tr.T, lambda *_a, _e=tr.plain()[0]: _e)
    rules = {}
    for p in perfs:
        rho_s, al_s, ald_s = p.plain()
        rules[sp.Derivative(p.f, (t, 2))] = rho_s * (al_s**2 - ald_s)
        rules[sp.Derivative(p.f, t)] = -al_s * rho_s
        rules[p.f] = rho_s
    return expr.xreplace(rules)


def _tan_free(expr: sp.Expr) -> sp.Expr:
    return expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))


def _is_zero(expr: sp.Expr) -> bool:
    """True when sympy reduces ``expr`` to 0 (expand, then trigsimp, then simplify)."""
    x = sp.expand(_tan_free(expr))
    if x == 0:
        return True
    x = sp.expand(sp.trigsimp(sp.together(x)))
    if x == 0:
        return True
    return sp.simplify(x) == 0


# ----------------------------------------------------------------------------- kinematics

def derive_polar_kinematics() -> dict:
    """Polar model (3.2) derived from the unicycle (2.1) and the change of variables (3.1).

    Returns
    -------
    dict
        ``rates``: (r', gamma', delta') in terms of (r, gamma, delta, v, omega), and
        ``residual``: derived minus printed (3.2), component by component (all zero).
    """
    x, y, th = sp.symbols("x y theta", real=True)
    rates_q = {x: v_s * sp.cos(th), y: v_s * sp.sin(th), th: w_s}          # (2.1)
    coords = (sp.sqrt(x**2 + y**2), sp.atan2(y, x) - th + sp.pi)           # (3.1): r, gamma
    coords = coords + (coords[1] + th,)                                    # delta = gamma + theta
    back = {x: -r * sp.cos(d), y: -r * sp.sin(d), th: d - g}               # inverse of (3.1)
    derived = tuple(sp.simplify(sum(sp.diff(c, q) * dq for q, dq in rates_q.items()).subs(back))
                    for c in coords)
    printed = (-v_s * sp.cos(g), sp.sin(g) / r * v_s - w_s, sp.sin(g) / r * v_s)   # (3.2)
    return {"rates": derived, "printed": printed,
            "residual": tuple(sp.simplify(a - b) for a, b in zip(derived, printed))}


def derive_tracking_error_dynamics() -> dict:
    """Error dynamics of chapter 4 derived from (2.1), compared with (4.3) and (4.15).

    The reference (x_d, y_d, theta_d) moves like a unicycle with velocities (v_d, omega_d);
    e = R(theta) (q_d - q) as defined below (4.2).

    Returns
    -------
    dict
        ``rates``: derived (e1', e2', e3') in terms of (e, v, omega, v_d, omega_d);
        ``residual_4_3``: printed (4.3) minus derived; ``rates_u``: derived rates after
        (4.1) is substituted; ``residual_4_15``: printed (4.15) minus ``rates_u``.
    """
    x, y, th, xd, yd, thd = sp.symbols("x y theta x_d y_d theta_d", real=True)
    u1, u2 = sp.symbols("u1 u2", real=True)
    rates_q = {x: v_s * sp.cos(th), y: v_s * sp.sin(th), th: w_s,
               xd: vd * sp.cos(thd), yd: vd * sp.sin(thd), thd: wd}
    c, s = sp.cos(th), sp.sin(th)
    err = (c * (xd - x) + s * (yd - y), -s * (xd - x) + c * (yd - y), thd - th)
    back = {xd: x + c * e1 - s * e2, yd: y + s * e1 + c * e2, thd: th + e3}
    derived = tuple(sp.simplify(sp.expand_trig(sum(sp.diff(ei, q) * dq for q, dq in rates_q.items()).subs(back)))
                    for ei in err)
    printed_4_3 = (vd * sp.cos(e3) - v_s + e2 * w_s, vd * sp.sin(e3) + e1 * w_s, wd - w_s)
    inputs = {v_s: vd * sp.cos(e3) - u1, w_s: wd - u2}                      # (4.1)
    rates_u = tuple(sp.expand(r_.subs(inputs)) for r_ in derived)
    printed_4_15 = (wd * e2 + u1 - e2 * u2, wd * e1 + sp.sin(e3) * vd + e1 * u2, u2)
    return {"rates": derived, "printed_4_3": printed_4_3,
            "residual_4_3": tuple(sp.simplify(p - q) for p, q in zip(printed_4_3, derived)),
            "rates_u": rates_u, "printed_4_15": printed_4_15,
            "residual_4_15": tuple(sp.simplify(p - q) for p, q in zip(printed_4_15, rates_u))}


def derive_dfl_linearization() -> dict:
    """Section 2.3: with v = xi, xi' = a and the inverse input map, (x'', y'') = (u1, u2).

    The inverse map a = u1 cos(theta) + u2 sin(theta), omega = (u2 cos(theta) - u1 sin(theta))/xi
    is the one :func:`pputils.families.closed_loop` uses.

    Returns
    -------
    dict
        ``accel``: (x'', y'') after the substitution (equal to (u1, u2)); ``residual``.
    """
    th, xi, a = sp.symbols("theta xi a", real=True)
    u1, u2 = sp.symbols("u1 u2", real=True)
    rates = {xi: a, th: w_s}
    accel = tuple(sum(sp.diff(vel, q) * dq for q, dq in rates.items()) for vel in (xi * sp.cos(th), xi * sp.sin(th)))
    inverse = {a: u1 * sp.cos(th) + u2 * sp.sin(th), w_s: (u2 * sp.cos(th) - u1 * sp.sin(th)) / xi}
    accel = tuple(sp.simplify(q.subs(inverse)) for q in accel)
    return {"accel": accel, "residual": (sp.simplify(accel[0] - u1), sp.simplify(accel[1] - u2))}


@functools.lru_cache(maxsize=None)
def _polar_rates():
    return derive_polar_kinematics()["rates"]


@functools.lru_cache(maxsize=None)
def _tv_rates():
    return derive_tracking_error_dynamics()["rates"]


# ----------------------------------------------------------------------------- law specifications

@dataclass
class _Spec:
    key: str
    title: str
    family: str                  # "polar", "tv", "dfl"
    law: tuple                   # (v, omega) for polar and tv, (u1, u2) for dfl
    V: sp.Expr
    claim: sp.Expr
    perfs: tuple = ()
    transforms: tuple = ()
    bound: str | None = None     # which coordinate is barrier-bounded, and how (see _sample)
    equations: dict = field(default_factory=dict)
    note: str = ""


def _polar_specs() -> list[_Spec]:
    s, c = sp.sin(g), sp.cos(g)
    al, al_g = PERF.alpha, PERF_G.alpha
    tr_r = _Transform("r", PERF)
    tr_r16 = _Transform("r", PERF_R)
    rho, rho_g = PERF.f, PERF_G.f
    out = []
    V33 = (r**2 + g**2 + k3 * d**2) / 2
    out.append(_Spec("3.3", "polar law of Aicardi et al.", "polar",
                     (k1 * r * c, k2 * g + k1 * s * c / g * (g + k3 * d)), V33,
                     -k1 * r**2 * c**2 - k2 * g**2, equations={"law": "(3.3)", "claim": "section 3.1"}))
    eps, J = tr_r.eps(r), tr_r.J(r)
    out.append(_Spec("3.5", "PP on the distance r", "polar",
                     (k1 * eps * c + k3 * al * r * c,
                      k2 * g + (k1 * eps / r + k3 * al) * s * c / g * (g + k3 * d) + k3 * eps * J * al * r * s**2 / g),
                     (eps**2 + g**2 + k3 * d**2) / 2,
                     -k1 * eps**2 * J * c**2 - k2 * g**2 - eps * J * al * r * (k3 - 1),
                     perfs=(PERF,), transforms=(tr_r,), bound="r", equations={"law": "(3.5)", "claim": "(3.6)"}))
    out.append(_Spec("3.9", "log-cos barrier on gamma", "polar",
                     (k1 * r * c, k2 * sp.tan(g) + k1 * (k3 * d + sp.tan(g)) * c**2),
                     r**2 / 2 - sp.log(c) + k3 * d**2 / 2, -k1 * r**2 * c**2 - k2 * sp.tan(g)**2,
                     bound="gamma_half", equations={"law": "(3.9)", "claim": "(3.10)"}))
    gh = g / rho
    V313 = r**2 / 2 - sp.log(sp.cos(gh)) + k3 * d**2 / 2
    claim313 = -k1 * r**2 * c**2 - k2 / rho * sp.tan(gh)**2
    for key, inner in (("3.13", sp.tan(g)), ("3.13c", sp.tan(gh))):
        out.append(_Spec(key, "time-varying bound on gamma" + (" (corrected)" if key.endswith("c") else ""), "polar",
                         (k1 * r * c, k2 * sp.tan(gh) + g * al
                          + k1 * rho * (k3 * d + inner / rho) * c * sp.cos(gh) * s / sp.sin(gh)),
                         V313, claim313, perfs=(PERF,), bound="gamma_tv",
                         equations={"law": "(3.13)", "claim": "(3.14)"}))
    gh = g / rho_g
    eps, J = tr_r16.eps(r), tr_r16.J(r)
    al_r = PERF_R.alpha
    V316 = eps**2 / 2 - sp.log(sp.cos(gh)) + k3 * d**2 / 2
    claim316 = -k1 * eps**2 * J**2 * c**2 - k2 / rho_g * sp.tan(gh)**2
    common = rho_g * (k3 * d + sp.tan(gh) / rho_g) * (k1 * J * eps / r + al_r) * sp.cos(gh) * c * s / sp.sin(gh)
    w316 = k2 * sp.tan(gh) + al_g * g + common
    out.append(_Spec("3.16", "PP on r and time-varying bound on gamma", "polar",
                     (k1 * c * eps * J + k3 * al_r * r * c, w316), V316, claim316,
                     perfs=(PERF_R, PERF_G), transforms=(tr_r16,), bound="r_gamma_tv",
                     equations={"law": "(3.16)", "claim": "(3.17)"}))
    out.append(_Spec("3.16c", "PP on r and time-varying bound on gamma (corrected)", "polar",
                     (k1 * c * eps * J + al_r * r * c,
                      w316 + rho_g * eps * J * al_r * r * s**2 * sp.cos(gh) / sp.sin(gh)), V316, claim316,
                     perfs=(PERF_R, PERF_G), transforms=(tr_r16,), bound="r_gamma_tv",
                     equations={"law": "(3.16) corrected", "claim": "(3.17)"}))
    return out


def _tv_specs() -> list[_Spec]:
    """Chapter 4: laws given as (u1, u2), turned into (v, omega) by (4.1)."""
    rho = PERF.f
    al = PERF.alpha

    def vw(u1, u2):
        return vd * sp.cos(e3) - u1, wd - u2                                # (4.1)

    out = [_Spec("4.2", "time-varying law (Samson type)", "tv",
                 vw(-k1 * e1, -k2bar * vd * sp.sin(e3) / e3 * e2 - k3 * e3),
                 k2bar / 2 * (e1**2 + e2**2) + e3**2 / 2, -k1 * k2bar * e1**2 - k3 * e3**2,
                 equations={"law": "(4.2)", "claim": "(4.7)"},
                 note="k1 and k3 may be any positive functions of (v_d, omega_d), e.g. the schedule (4.10)-(4.11)."),
           _Spec("4.13", "pendulum-like Lyapunov function", "tv",
                 (k1 * e1 + vd * sp.cos(e3), wd + vd * e2 / k3 + sp.sin(e3)),   # (4.13) gives v, omega directly
                 (e1**2 + e2**2) / 2 + k3 * (1 - sp.cos(e3)), -k1 * e1**2 - k3 * sp.sin(e3)**2,
                 equations={"law": "(4.13)", "claim": "(4.14)"}),
           _Spec("4.17", "log-cos bound on e3", "tv",
                 vw(-k1 * e1, -k2 / k3 * vd * e2 * sp.cos(e3) - sp.tan(e3)),
                 k2 / 2 * (e1**2 + e2**2) - k3 * sp.log(sp.cos(e3)), -k1 * k2 * e1**2 - k3 * sp.tan(e3)**2,
                 bound="e3_half", equations={"law": "(4.17)", "claim": "(4.18)"})]
    eh = e3 / rho_bar
    out.append(_Spec("4.20", "constant bound on e3", "tv",
                     vw(-k1 * e1, -k2 * rho_bar / k3 * vd * e2 * sp.cos(eh) / sp.sin(eh) * sp.sin(e3) - sp.tan(eh)),
                     k2 / 2 * (e1**2 + e2**2) - k3 * sp.log(sp.cos(eh)),
                     -k1 * k2 * e1**2 - k3 / rho_bar * sp.tan(eh)**2,
                     bound="e3_bar", equations={"law": "(4.20)", "claim": "(4.21)"}))
    eh = e3 / rho
    out.append(_Spec("4.23", "time-varying bound on e3", "tv",
                     vw(-k1 * e1, -e3 * al - k2 * rho / k3 * vd * e2 * sp.cos(eh) / sp.sin(eh) * sp.sin(e3)
                        - sp.tan(eh)),
                     k2 / 2 * (e1**2 + e2**2) - k3 * sp.log(sp.cos(eh)),
                     -k1 * k2 * e1**2 - k3 / rho * sp.tan(eh)**2,
                     perfs=(PERF,), bound="e3_tv", equations={"law": "(4.23)", "claim": "(4.24)"}))
    return out


def _dfl_specs() -> list[_Spec]:
    al = PERF.alpha
    ald = sp.diff(al, t)
    tx, ty = _Transform("x", PERF), _Transform("y", PERF)
    eps_x, eps_y, Jx, Jy = tx.eps(ex), ty.eps(ey), tx.J(ex), ty.J(ey)
    pd = _Spec("2.17", "DFL with a PD law", "dfl", (-kp1 * ex - kd1 * dex, -kp2 * ey - kd2 * dey),
               (kp1 * ex**2 + dex**2 + kp2 * ey**2 + dey**2) / 2, -kd1 * dex**2 - kd2 * dey**2,
               equations={"law": "(2.17)", "claim": "ours (the thesis gives none)"})
    law = tuple(-kd * (de + al * e) - ke * J * eps - ald * e - al * de
                for e, de, kd, ke, J, eps in ((ex, dex, kd1, ke1, Jx, eps_x), (ey, dey, kd2, ke2, Jy, eps_y)))
    V = ((dex + al * ex)**2 + (dey + al * ey)**2) / 2 + (ke1 * eps_x**2 + ke2 * eps_y**2) / 2
    claim = -(kd1 * dex**2 + kd2 * dey**2) - al**2 * (kd1 * ex**2 + kd2 * ey**2)
    pp = _Spec("2.19", "DFL with PP on x and y", "dfl", law, V, claim, perfs=(PERF,), transforms=(tx, ty),
               bound="xy", equations={"law": "(2.19)", "claim": "(2.21)"})
    return [pd, pp]


@functools.lru_cache(maxsize=None)
def _specs() -> dict[str, _Spec]:
    return {s.key: s for s in _dfl_specs() + _polar_specs() + _tv_specs()}


def _registry_keys() -> tuple[str, ...]:
    from ..registry import LAWS
    return tuple(LAWS)


#: every law of the registry (each needs a spec here; the tests name a law that has none)
CHECK_KEYS = _registry_keys()


# ----------------------------------------------------------------------------- V' along the closed loop

def _closed_loop(spec: _Spec) -> tuple[tuple, tuple]:
    """States and their rates with the law substituted."""
    if spec.family == "polar":
        sub = {v_s: spec.law[0], w_s: spec.law[1]}
        return (r, g, d), tuple(x.subs(sub) for x in _polar_rates())
    if spec.family == "tv":
        sub = {v_s: spec.law[0], w_s: spec.law[1]}
        return (e1, e2, e3), tuple(x.subs(sub) for x in _tv_rates())
    return (ex, ey, dex, dey), (dex, dey, spec.law[0], spec.law[1])     # e'' = u (section 2.3)


def _vdot(spec: _Spec) -> sp.Expr:
    """V' = dV/dt + sum_i dV/dx_i f_i along the closed loop."""
    states, rates = _closed_loop(spec)
    return sp.diff(spec.V, t) + sum(sp.diff(spec.V, x) * fx for x, fx in zip(states, rates))


# ----------------------------------------------------------------------------- numeric sampling

_HALF_PI = 0.5 * np.pi


def _Tb(eh, Mv):
    return np.log((Mv + eh) / (Mv * (1.0 - eh)))


def _dTb(eh, Mv):
    return 1.0 / (Mv + eh) + 1.0 / (1.0 - eh)


def _sample(spec: _Spec, n: int, seed: int) -> tuple[dict, dict]:
    """Random feasible points: values of every plain symbol, and the pputils parameter dict.

    Gains in (0.1, 5) (k3 in (1, 5) for (3.5)); rho0 in (0.5, 3), rho_inf in (0.01, 0.4), l in (0.2, 4), M in (0.05, 1);
    t in (0, 4). Each bounded coordinate is drawn strictly inside its bound (99.9 %), the
    transformed errors with T_b of (2.6) (branch e(0) >= 0) and an exponential rho(t).
    """
    rng = np.random.default_rng(seed)
    U = lambda a, b: rng.uniform(a, b, n)  # noqa: E731
    vals: dict = {}
    pp: dict = {}
    for sym, name in ((k1, "k1"), (k2, "k2"), (k3, "k3"), (k2bar, "k2bar"), (kp1, "kp1"), (kp2, "kp2"),
                      (kd1, "kd1"), (kd2, "kd2"), (ke1, "keps1"), (ke2, "keps2")):
        vals[sym] = pp[name] = U(0.1, 5.0)
    if spec.key == "3.5":
        vals[k3] = pp["k3"] = U(1.0, 5.0)       # (3.6) is <= 0 only for k3 >= 1 (Proposition 3.1)
    vals[M] = pp["M"] = pp["M_r"] = U(0.05, 1.0)
    vals[rho_bar] = pp["rho_bar"] = U(0.1, 1.0)
    tt = U(0.0, 4.0)
    vals[t] = tt
    for perf, sfx in ((PERF, ""), (PERF_R, "_r"), (PERF_G, "_g")):
        r0, ri, l = U(0.5, 3.0), U(0.01, 0.4), U(0.2, 4.0)
        pp["rho0" + sfx], pp["rho_inf" + sfx], pp["l" + sfx] = r0, ri, l
        ex_ = np.exp(-l * tt)
        rho_v = (r0 - ri) * ex_ + ri
        al_v = l * (r0 - ri) * ex_ / rho_v
        rho_s, al_s, ald_s = perf.plain()
        vals[rho_s], vals[al_s] = rho_v, al_v
        vals[ald_s] = -l * l * (r0 - ri) * ex_ / rho_v + al_v**2      # alpha' = -rho''/rho + alpha^2
    inside = U(-0.999, 0.999)
    rho_main = vals[PERF.plain()[0]]
    if spec.family == "polar":
        rho_r = vals[(PERF_R if spec.key.startswith("3.16") else PERF).plain()[0]]
        vals[r] = rho_r * U(0.001, 0.999) if spec.bound and spec.bound.startswith("r") else U(0.01, 3.0)
        if spec.bound == "gamma_half":
            vals[g] = _HALF_PI * inside
        elif spec.bound in ("gamma_tv", "r_gamma_tv"):
            rho_gv = vals[PERF_G.plain()[0]] if spec.bound == "r_gamma_tv" else rho_main
            vals[g] = np.minimum(_HALF_PI * rho_gv, np.pi) * inside
        else:
            vals[g] = np.pi * inside
        vals[d] = U(-np.pi, np.pi)
    elif spec.family == "tv":
        vals[e1], vals[e2], vals[vd], vals[wd] = U(-2, 2), U(-2, 2), U(-2, 2), U(-1, 1)
        half = {"e3_half": _HALF_PI, "e3_bar": _HALF_PI * vals[rho_bar],
                "e3_tv": np.minimum(_HALF_PI * rho_main, np.pi)}.get(spec.bound, np.pi)
        vals[e3] = half * inside
    else:
        for sym in (ex, ey):
            vals[sym] = rho_main * np.where(inside > 0, inside, vals[M] * inside)   # inside (-M rho, rho)
        vals[dex], vals[dey] = U(-2, 2), U(-2, 2)
        pp["sx"] = pp["sy"] = 1.0
    for tr in spec.transforms:
        rho_v = vals[tr.perf.plain()[0]]
        e_v = {"r": vals.get(r), "x": vals.get(ex), "y": vals.get(ey)}[tr.name]
        eps_s, J_s = tr.plain()
        vals[eps_s] = _Tb(e_v / rho_v, vals[M])
        vals[J_s] = _dTb(e_v / rho_v, vals[M]) / rho_v
    return vals, pp


def _evaluate(expr: sp.Expr, vals: dict) -> np.ndarray:
    syms = sorted(expr.free_symbols, key=str)
    f = sp.lambdify(syms, expr, modules="numpy")
    n = len(next(iter(vals.values())))
    return np.broadcast_to(np.asarray(f(*[vals[s] for s in syms]), dtype=float), (n,))


# ----------------------------------------------------------------------------- the check

@dataclass(frozen=True)
class LyapunovCheck:
    """Result of checking one law's Lyapunov claim.

    Attributes
    ----------
    key, title : str
        Law key (as in :data:`pputils.LAWS`) and a one-line description.
    V, claim, vdot, residual : sympy.Expr
        Lyapunov function, claimed V', derived V' and residual V' - claim, in the thesis'
        plain symbols (rho, alpha, eps, J). ``residual`` is 0 when the claim holds.
    decided_by : {"simplify", "numeric"}
        "simplify": sympy reduced the residual to 0. "numeric": it did not, and the
        evaluation at ``n_points`` feasible points decided (zero within ``REL_TOL``, or not).
    holds : bool
        Whether V' equals the claim exactly.
    max_abs_residual : float
        Largest |residual| over the random points.
    max_vdot : float
        Largest derived V' over the points (> 0 means V increases somewhere).
    counterexample : dict or None
        For a failing claim, the point where V' - claim is largest (plain symbol names).
    law_mismatch : float
        Largest relative difference between this transcription and :mod:`pputils.laws`
        (law, V and claim) over the points; ~1e-12 when they agree.
    """

    key: str
    title: str
    equations: dict
    V: sp.Expr
    claim: sp.Expr
    vdot: sp.Expr
    residual: sp.Expr
    decided_by: str
    holds: bool
    max_abs_residual: float
    max_vdot: float
    n_points: int
    counterexample: dict | None
    law_mismatch: float
    law: tuple = ()

    def latex(self, which: str) -> str:
        """LaTeX of ``"V"``, ``"claim"``, ``"vdot"``, ``"residual"`` (``"0"`` when zero) or ``"law"``."""
        if which == "law":
            return r",\quad ".join(sp.latex(_pretty(x)) for x in self.law)
        expr = getattr(self, which)
        return "0" if expr == 0 else sp.latex(_pretty(expr))


def _pretty(expr: sp.Expr) -> sp.Expr:
    """Write gamma/rho as hat-gamma (and e3/rho as hat-e3) for display."""
    rules = {}
    for a in sp.preorder_traversal(expr):
        if isinstance(a, (sp.sin, sp.cos, sp.tan)) and isinstance(a.args[0], sp.Mul):
            arg = a.args[0]
            num = arg.as_numer_denom()
            if num[0] in (g, e3) and num[1] != 1:
                rules[arg] = sp.Symbol(r"\hat{\gamma}" if num[0] == g else r"\hat{e}_3", real=True)
    return expr.xreplace(rules)


def _pputils_mismatch(spec: _Spec, law_plain: tuple, V_plain, claim_plain, vals, pp, n_max: int = 200) -> float:
    """Largest relative difference between the transcription and pputils.laws (law, V, claim).

    pputils takes scalar parameters, so the comparison runs point by point over the first
    ``n_max`` points.
    """
    from ..registry import LAWS
    L = LAWS[spec.key]
    if spec.family == "tv":
        vals = dict(vals)
        vals[wd] = np.zeros_like(vals[t])                # pputils runs chapter 4 with omega_d = 0
        sym = (vd * sp.cos(e3) - law_plain[0], wd - law_plain[1], V_plain, claim_plain)   # (4.1) inverted
        coords = (e1, e2, e3)
    else:
        sym = (*law_plain, V_plain, claim_plain)
        coords = (r, g, d) if spec.family == "polar" else (ex, ey, dex, dey)
    ref = np.array([_evaluate(b, vals) for b in sym])
    worst = 0.0
    for i in range(min(n_max, ref.shape[1])):
        p = {k: float(np.asarray(v)[i]) if np.ndim(v) else float(v) for k, v in pp.items()}
        args = (float(vals[t][i]), *(float(vals[c][i]) for c in coords))
        if spec.family == "tv":
            num = (*L.control(*args, float(vals[vd][i]), p), L.lyapunov(*args, p),
                   L.vdot_claim(*args, float(vals[vd][i]), p))
        else:
            num = (*L.control(*args, p), L.lyapunov(*args, p), L.vdot_claim(*args, p))
        diff = np.abs(np.array(num, dtype=float) - ref[:, i]) / (1.0 + np.abs(ref[:, i]))
        worst = max(worst, float(np.max(diff)))
    return worst


@functools.lru_cache(maxsize=None)
def lyapunov_check(key: str, n_points: int = N_POINTS, seed: int = SEED) -> LyapunovCheck:
    """Check the Lyapunov claim of law ``key`` (see the module docstring for the method).

    Parameters
    ----------
    key : str
        One of :data:`CHECK_KEYS`.
    n_points, seed : int
        Number and seed of the random feasible points of the numeric stage.

    Returns
    -------
    LyapunovCheck
    """
    try:
        spec = _specs()[key]
    except KeyError:
        raise ValueError(f"law {key} has no symbolic spec in pputils.verification.symbolic "
                         "(add it to _polar_specs, _tv_specs or _dfl_specs)") from None
    plain = functools.partial(_to_plain, perfs=spec.perfs, transforms=spec.transforms)
    vdot = plain(_vdot(spec))
    claim = plain(spec.claim)
    residual = sp.expand(_tan_free(vdot - claim))
    zero = _is_zero(residual)
    vals, pp = _sample(spec, n_points, seed)
    res_v = _evaluate(residual, vals)
    vdot_v = _evaluate(vdot, vals)
    claim_v = _evaluate(claim, vals)
    numerically_zero = bool(np.all(np.abs(res_v) <= REL_TOL * (1 + np.abs(vdot_v) + np.abs(claim_v))))
    holds = zero or numerically_zero
    if zero:
        residual = sp.Integer(0)
    else:
        residual = sp.factor(sp.trigsimp(residual))
    counter = None
    if not holds:
        i = int(np.argmax(res_v))
        counter = {str(s): float(vals[s][i]) for s in vals}
        counter.update({"residual": float(res_v[i]), "vdot": float(vdot_v[i]), "claim": float(claim_v[i])})
    law_plain = tuple(plain(x) for x in spec.law)
    mismatch = _pputils_mismatch(spec, law_plain, plain(spec.V), claim, vals, pp)
    vdot_display = claim if holds else claim + residual      # our V' = claim + residual
    return LyapunovCheck(key, spec.title, dict(spec.equations), plain(spec.V), claim, vdot_display, residual,
                         "simplify" if zero else "numeric", bool(holds), float(np.max(np.abs(res_v))),
                         float(np.max(vdot_v)), n_points, counter, mismatch, law_plain)


def expected_residual(key: str) -> sp.Expr:
    """Our hand derivation of the residual V' - claim of a failing claim (0 for the others).

    * (2.19): -2 alpha e'^T K_v e (the cross term dropped in (B.1));
    * (3.13): k1 sin(gamma) cos(gamma) (tan(gamma/rho) - tan(gamma)) / rho;
    * (3.16): alpha_r eps J r (1 - k3 cos^2 gamma) + (k3 - 1) alpha_r (k3 delta + tan(gamma/rho_g)/rho_g) sin(gamma) cos(gamma).

    :func:`residual_matches` checks them against the sympy derivation.
    """
    s, c = sp.sin(g), sp.cos(g)
    rho, al = PERF.plain()[:2]
    rho_g = PERF_G.plain()[0]
    al_r = PERF_R.plain()[1]
    eps_r, J_r = _Transform("r", PERF_R).plain()
    return {
        "2.19": -2 * al * (kd1 * dex * ex + kd2 * dey * ey),
        "3.13": k1 * s * c * (sp.tan(g / rho) - sp.tan(g)) / rho,
        "3.16": al_r * eps_r * J_r * r * (1 - k3 * c**2) + (k3 - 1) * al_r * (k3 * d + sp.tan(g / rho_g) / rho_g) * s * c,
    }.get(key, sp.Integer(0))


def residual_matches(key: str) -> bool:
    """True when the derived residual of ``key`` equals :func:`expected_residual` (decided by sympy)."""
    return _is_zero(lyapunov_check(key).residual - expected_residual(key))


def check_all(n_points: int = N_POINTS, seed: int = SEED) -> dict[str, LyapunovCheck]:
    """:func:`lyapunov_check` for every key of :data:`CHECK_KEYS`."""
    return {k: lyapunov_check(k, n_points, seed) for k in CHECK_KEYS}


# ----------------------------------------------------------------------------- instrumental results

def lateral_linear_part(key: str) -> tuple:
    """The linear part of the lateral error's rate at the goal, for chapter-4 law ``key`` driven by
    the heating function (4.4): the row of e2' in the Jacobian of the closed loop in the states
    (e1, e2, e3, x_d), with v_d = -k4 x_d + tanh(k5 e2 / 2) sin t and omega_d = 0, at e = 0, x_d = 0
    (the law's removable 0/0 at e3 = 0 taken as its limit).

    e2' = v_d sin e3 - omega e1 (derived from (2.1), see :func:`derive_tracking_error_dynamics`)
    is a sum of products of two quantities that vanish at the goal, so every entry is 0 for every
    law and gain. The closed loop is smooth with a Jacobian bounded and Lipschitz uniformly in t, so
    an exponentially stable goal would have an exponentially stable linearization; one in which e2
    does not move is not: no chapter-4 law converges exponentially with the heating function.

    Parameters
    ----------
    key : str
        A chapter-4 law: "4.2", "4.13", "4.17", "4.20" or "4.23".

    Returns
    -------
    tuple
        The four entries, d(e2')/d(e1, e2, e3, x_d) at the goal (sympy expressions).

    Raises
    ------
    ValueError
        ``key`` is not a chapter-4 law.
    """
    spec = _specs()[key]
    if spec.family != "tv":
        raise ValueError(f"law {key!r} is not a chapter-4 (time-varying) law")
    xd, k4, k5 = sp.symbols("x_d k4 k5", real=True)
    rate = _closed_loop(spec)[1][1].subs({vd: -k4 * xd + sp.tanh(k5 * e2 / 2) * sp.sin(t), wd: 0})
    return tuple(sp.simplify(sp.limit(sp.diff(rate, z).subs({e1: 0, e2: 0, xd: 0}), e3, 0)) for z in (e1, e2, e3, xd))


def _T_expr(kind: str, x: sp.Expr, positive: bool = True) -> sp.Expr:
    """T_a or T_b of (2.6) as a sympy expression of the modulated error x."""
    if kind == "a":
        return sp.log((M + x) / (1 - x)) if positive else sp.log((1 + x) / (M - x))
    return sp.log((M + x) / (M * (1 - x))) if positive else sp.log(M * (1 + x) / (M - x))


def eps_over_e_limit(kind: str = "b", positive: bool = True) -> sp.Expr:
    """Limit of eps/e = T(e/rho)/e as e -> 0 (section 2.2), for T_a or T_b of (2.6).

    For T_b it is E = (1 + M)/(rho M); for T_a with 0 < M < 1 it is infinite, because
    T_a(0) = ln M != 0 (the one-sided limit from the side e(0) lies on is returned).
    """
    e_, rho_ = sp.Symbol("e", real=True), sp.Symbol("rho", positive=True)
    Mm = sp.Symbol("M", positive=True)
    expr = _T_expr(kind, e_ / rho_, positive).subs(M, Mm) / e_
    if kind == "a":
        expr = expr.subs(Mm, sp.Rational(1, 2))        # any 0 < M < 1: ln M < 0
    return sp.simplify(sp.limit(expr, e_, 0, "+" if positive else "-"))


def _ratio_fn(kind: str, Mv: float, positive: bool) -> Callable:
    """x -> x T'(x)/T(x) = eps J e / eps^2 (rho cancels: J = T'/rho, e = rho x)."""
    x = sp.Symbol("x", real=True)
    T = _T_expr(kind, x, positive).subs(M, Mv)
    return sp.lambdify(x, x * sp.diff(T, x) / T, "numpy")


def mu_inequality(Mv: float, kind: str = "b", positive: bool = True, n_grid: int = 20001) -> dict:
    """Best mu in eps J e >= mu eps^2 (2.10), (C.1), over the whole performance domain.

    eps J e / eps^2 = x T'(x)/T(x) with x = e/rho, independent of rho. The best mu is
    its infimum over the domain ((-M, 1) for e(0) >= 0, (-1, M) for e(0) <= 0); it is
    found on a dense grid and refined with a bounded scalar minimization.

    Returns
    -------
    dict
        ``mu`` (the infimum; -inf if eps J e < 0 somewhere), ``argmin`` (x at the
        infimum), ``holds`` (mu > 0), and for a failure ``negative_on`` (an interval
        of x where eps J e < 0).
    """
    lo, hi = (-Mv, 1.0) if positive else (-1.0, Mv)
    f = _ratio_fn(kind, Mv, positive)
    x = np.linspace(lo, hi, n_grid)[1:-1]
    x = x[np.abs(x) > 1e-9]
    with np.errstate(divide="ignore", invalid="ignore"):
        y = f(x)
    if kind == "a" and Mv < 1:
        zero = (1 - Mv) / 2 if positive else -(1 - Mv) / 2          # T_a vanishes here, not at 0
        neg = (0.0, zero) if positive else (zero, 0.0)
        return {"mu": -np.inf, "argmin": zero, "holds": False, "negative_on": neg,
                "min_on_grid": float(np.nanmin(y))}
    i = int(np.nanargmin(y))
    a, b = x[max(i - 1, 0)], x[min(i + 1, len(x) - 1)]
    res = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-12})
    mu = float(min(res.fun, y[i]))
    return {"mu": mu, "argmin": float(res.x), "holds": mu > 0, "negative_on": None}


def mu_series_at_zero(kind: str = "b") -> sp.Expr:
    """First terms of x T_b'(x)/T_b(x) at x = 0: 1 + (1 - 1/M) x / 2 + ..., so mu < 1 for M < 1."""
    x = sp.Symbol("x", real=True)
    T = _T_expr(kind, x)
    return sp.series(x * sp.diff(T, x) / T, x, 0, 2).removeO().simplify()


def limit_A8() -> sp.Expr:
    """(A.8): lim_{x -> 0} (tan x - x)/tan^2 x (= 0)."""
    x = sp.Symbol("x", real=True)
    return sp.limit((sp.tan(x) - x) / sp.tan(x)**2, x, 0)


def limit_sin_ratio() -> sp.Expr:
    """(C.22)/(D.2): lim_{gamma -> 0} sin(gamma)/sin(gamma/rho) (= rho)."""
    rho_ = sp.Symbol("rho", positive=True)
    return sp.limit(sp.sin(g) / sp.sin(g / rho_), g, 0)


def check_2_15_2_16() -> dict:
    """d/dt (e/eps) of (2.15) and d/dt (e/tan(e_hat)) of (2.16), (A.7), against the printed forms.

    Returns
    -------
    dict
        ``residual_2_15`` (0: (2.15) is right) and ``residual_2_16`` = printed - derived for
        (2.16); the printed last term -alpha e e_hat lacks the factor 1/sin^2(e_hat).
    """
    e_ = sp.Function("e", real=True)(t)
    tr = _Transform("e", PERF)
    rho, al = PERF.f, PERF.alpha
    de = sp.diff(e_, t)
    eps, J = tr.eps(e_), tr.J(e_)
    derived_15 = sp.diff(e_ / eps, t)
    printed_15 = de * (1 / eps - e_ * J / eps**2) - al * J * (e_ / eps)**2
    eh = e_ / rho
    derived_16 = sp.diff(e_ / sp.tan(eh), t)
    printed_16 = de * (-eh + (sp.tan(eh) - eh) / sp.tan(eh)**2) - al * e_ * eh
    plain = functools.partial(_to_plain, perfs=(PERF,), transforms=(tr,))
    es, des = sp.symbols("e \\dot{e}", real=True)
    sub = {sp.Derivative(e_, t): des, e_: es}

    def p(x):
        return sp.simplify(_tan_free(plain(x.xreplace({sp.Derivative(e_, t): des}))).xreplace(sub).subs(e_, es))

    return {"residual_2_15": p(printed_15 - derived_15), "residual_2_16": p(printed_16 - derived_16),
            "derived_2_16": p(derived_16)}


def oscillator_roots() -> dict:
    """Roots of s^2 + kd s + kN^2 (4.8): complex (under-damped) iff kd < 2 kN."""
    s_, kd_, kn = sp.symbols("s \\bar{k}_d \\bar{k}_N", positive=True)
    disc = sp.discriminant(s_**2 + kd_ * s_ + kn**2, s_)
    return {"discriminant": disc, "roots": sp.solve(s_**2 + kd_ * s_ + kn**2, s_)}


def appendix_c_checks() -> dict[str, dict]:
    """V' of the two designs of appendix C.2 for a PP transformation of gamma: (C.6)->(C.8), (C.12)->(C.13).

    V = (r^2 + eps^2 + delta^2)/2 with eps = T(gamma/rho) (C.4). Returns, per design,
    the residual V' - claim in plain symbols (0 when the claim holds).
    """
    tr = _Transform("gamma", PERF)
    eps, J = tr.eps(g), tr.J(g)
    al = PERF.alpha
    s, c = sp.sin(g), sp.cos(g)
    V = (r**2 + eps**2 + d**2) / 2
    designs = {
        "C.6": ((k1 * r * c, None, k1 / J * d * (s * c / g) / (eps / g)),
                -k1 * r**2 * c**2 - k2 * eps**2 * J**2),
        "C.12": ((k1 * r * c - k3 * d * r * s, None, (k1 - k3 * r**2) * s * c / (eps * J) * d),
                 -k1 * r**2 * c**2 - k2 * eps**2 * J**2 - k3 * d**2 * s**2),
    }
    out = {}
    for name, ((v, _, wt), claim) in designs.items():
        w = k2 * eps * J + al * g + s / r * v + wt
        rates = [x.subs({v_s: v, w_s: w}) for x in _polar_rates()]
        vdot = sp.diff(V, t) + sum(sp.diff(V, x) * fx for x, fx in zip((r, g, d), rates))
        res = _to_plain(vdot - claim, (PERF,), (tr,))
        res = sp.Integer(0) if _is_zero(res) else sp.factor(sp.trigsimp(sp.expand(res)))
        out[name] = {"residual": res, "holds": res == 0}
    return out


def _num(v: float, spec: str) -> str:
    """``format(v, spec)``, or ``< 1e-12`` for round-off (see :data:`ROUND_OFF`)."""
    if abs(v) < ROUND_OFF:  # 0 included: an exact 0 on one CPU is 1e-16 on another
        return f"> -{ROUND_OFF:.0e}" if v < 0 else f"< {ROUND_OFF:.0e}"
    return format(v, spec)


def check_table(checks: dict) -> str:
    """The Markdown table of the verification appendix: one row per :class:`LyapunovCheck`.

    Parameters
    ----------
    checks : dict of str to LyapunovCheck
        What :func:`check_all` returns.

    Returns
    -------
    str
        Columns key, law, claim, verdict, what decided it, the largest ``|residual|``, the
        largest V' found and the mismatch against the :mod:`pputils.laws` implementation;
        numbers below :data:`ROUND_OFF` are printed as ``< 1e-12``, so that the table is the
        same on every machine.
    """
    head = ("| key | law | claim | verdict | decided by | max \\|residual\\| | max V' | vs pputils |\n"
            "|---|---|---|---|---|---|---|---|\n")
    rows = [f"| `{key}` | {c.equations['law']} | {c.equations['claim']} | "
            f"{'holds' if c.holds else '**fails**'} | {c.decided_by} | {_num(c.max_abs_residual, '.2g')} | "
            f"{_num(c.max_vdot, '.3g')} | {_num(c.law_mismatch, '.0e')} |" for key, c in checks.items()]
    return head + "\n".join(rows)
