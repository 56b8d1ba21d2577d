"""Every control law of the thesis, its Lyapunov function V and the V' the thesis claims, in thesis order.

Each takes the coordinates the thesis writes it in (:mod:`pputils.families`) and the parameters
``p`` (names: :mod:`pputils.registry`); all are elementwise, floats for one run, arrays for a batch.
Where a printed law does not give the V' the thesis claims, our correction sits beside it under the
key with a ``c`` suffix (3.13c, 3.16c): compare the two functions to see the erratum. The registry
entries at the end hold every other fact (defaults, bounds, ranges, integrator, Monte Carlo boxes).

Parameters
----------
t : float or ndarray
    Time (s).
r, gamma, delta : float or ndarray
    Polar coordinates (3.1) of the polar laws (chapter 3).
e1, e2, e3, vd : float or ndarray
    Tracking error and reference velocity of the time-varying laws (chapter 4).
ex, ey, dex, dey : float or ndarray
    Position error and its rate of the DFL laws (section 2.3).
p : dict
    The law's parameters (:mod:`pputils.registry` lists the names).
k4, k5, kd, kn2 : float
    Generator parameters (4.4), (4.8).
"""
from __future__ import annotations

import numpy as np

from . import checks
from . import performance as pf
from .performance import sin2_over, sin_over, sin_ratio, sincos_over
from .registry import Derived, FromStart, Law, register


HALF_PI = 0.5 * np.pi


def _pp_r(t, r, rho0, rho_inf, l, M):
    """Prescribed performance of e = r > 0 (branch e(0) > 0 of T_b): (rho, alpha, eps, J, eps/e)."""
    rh = pf.rho(t, rho0, rho_inf, l)
    al = pf.alpha(t, rho0, rho_inf, l)
    eh = r / rh
    return rh, al, pf.T_b(eh, M), pf.jacobian(eh, rh, M), pf.eps_over_e(r, rh, M)


def _gamma_hat(t, gamma, p, s=""):
    """(rho, alpha, gamma/rho) of the time-varying bound named by the suffix ``s``."""
    rh = pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return rh, pf.alpha(t, p["rho0" + s], p["rho_inf" + s], p["l" + s]), gamma / rh


def _dfl_pp(t, e, p, sign):
    rh = pf.rho(t, p["rho0"], p["rho_inf"], p["l"])
    eh = e / rh
    positive = sign >= 0
    return pf.T_b(eh, p["M"], positive), pf.jacobian(eh, rh, p["M"], positive)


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


def dfl_2_19(t, ex, ey, dex, dey, p):
    """DFL with prescribed performance on x and y (2.19).

    u = -K_v (e' + alpha e) - K_eps J_T eps - alpha' e - alpha e'; the sign of each e_i(0),
    ``p["sx"]`` and ``p["sy"]``, picks the branch of T_b.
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
    """Lyapunov function (2.20): |e' + alpha e|^2/2 + eps^T K_eps eps/2."""
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    epx, _ = _dfl_pp(t, ex, p, p["sx"])
    epy, _ = _dfl_pp(t, ey, p, p["sy"])
    return 0.5 * ((dex + al * ex) ** 2 + (dey + al * ey) ** 2) + 0.5 * (p["keps1"] * epx**2 + p["keps2"] * epy**2)


def Vdot_2_19(t, ex, ey, dex, dey, p):
    """The derivative claimed in (2.21): -e'^T K_v e' - alpha^2 e^T K_v e.

    Finding: along (2.19) V' = -(e' + alpha e)^T K_v (e' + alpha e) (:func:`Vdot_2_19_true`):
    (B.1) drops the cross term -2 alpha e'^T K_v e. Still <= 0, so only the expression is wrong.
    """
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    return -(p["kd1"] * dex**2 + p["kd2"] * dey**2) - al**2 * (p["kd1"] * ex**2 + p["kd2"] * ey**2)


def Vdot_2_19_true(t, ex, ey, dex, dey, p):
    """The derivative that (2.19) really gives: -(e' + alpha e)^T K_v (e' + alpha e)."""
    al = pf.alpha(t, p["rho0"], p["rho_inf"], p["l"])
    return -p["kd1"] * (dex + al * ex) ** 2 - p["kd2"] * (dey + al * ey) ** 2


# ----------------------------------------------------------------------------- (3.3), (3.5), (3.9)

def law_3_3(t, r, gamma, delta, p):
    """Polar-coordinate law of Aicardi et al. (3.3).

    v = k1 r cos(gamma); omega = k2 gamma + k1 (sin gamma cos gamma / gamma)(gamma + k3 delta),
    with sin(gamma)cos(gamma)/gamma -> 1 at gamma = 0.
    """
    v = p["k1"] * r * np.cos(gamma)
    w = p["k2"] * gamma + p["k1"] * sincos_over(gamma) * (gamma + p["k3"] * delta)
    return v, w


def V_3_3(t, r, gamma, delta, p):
    """V = (r^2 + gamma^2 + k3 delta^2)/2 (section 3.1)."""
    return 0.5 * (r**2 + gamma**2 + p["k3"] * delta**2)


def Vdot_3_3(t, r, gamma, delta, p):
    """Claimed: V' = -k1 r^2 cos^2 gamma - k2 gamma^2 (section 3.1)."""
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] * gamma**2


def law_3_5(t, r, gamma, delta, p):
    """Prescribed performance on the distance r (3.5), with T = T_b.

    v = k1 eps cos(gamma) + k3 alpha r cos(gamma)
    omega = k2 gamma + (k1 eps/r + k3 alpha)(sin g cos g / g)(gamma + k3 delta) + k3 eps J alpha r sin^2(gamma)/gamma,
    with eps/r -> E = (1 + M)/(rho M) at r = 0 and sin^2(gamma)/gamma -> 0 at gamma = 0.
    """
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    rh, al, eps, J, eoe = _pp_r(t, r, p["rho0"], p["rho_inf"], p["l"], p["M"])
    c = np.cos(gamma)
    v = k1 * eps * c + k3 * al * r * c
    w = (k2 * gamma + (k1 * eoe + k3 * al) * sincos_over(gamma) * (gamma + k3 * delta)
         + k3 * eps * J * al * r * sin2_over(gamma))
    return v, w


def V_3_5(t, r, gamma, delta, p):
    """V = (eps^2 + gamma^2 + k3 delta^2)/2 (3.4)."""
    eps = pf.T_b(r / pf.rho(t, p["rho0"], p["rho_inf"], p["l"]), p["M"])
    return 0.5 * (eps**2 + gamma**2 + p["k3"] * delta**2)


def Vdot_3_5(t, r, gamma, delta, p):
    """Claimed (3.6): -k1 eps^2 J cos^2 gamma - k2 gamma^2 - eps J alpha r (k3 - 1)."""
    rh, al, eps, J, _ = _pp_r(t, r, p["rho0"], p["rho_inf"], p["l"], p["M"])
    return -p["k1"] * eps**2 * J * np.cos(gamma) ** 2 - p["k2"] * gamma**2 - eps * J * al * r * (p["k3"] - 1.0)


def law_3_9(t, r, gamma, delta, p):
    """Log-cos barrier on gamma (3.9), keeping gamma in (-pi/2, pi/2).

    v = k1 r cos(gamma); omega = k2 tan(gamma) + k1 (k3 delta + tan gamma) cos^2(gamma).
    """
    k1 = p["k1"]
    c = np.cos(gamma)
    tg = np.tan(gamma)
    return k1 * r * c, p["k2"] * tg + k1 * (p["k3"] * delta + tg) * c**2


def V_3_9(t, r, gamma, delta, p):
    """V = r^2/2 - ln cos(gamma) + k3 delta^2/2 (3.8)."""
    return 0.5 * r**2 - np.log(np.cos(gamma)) + 0.5 * p["k3"] * delta**2


def Vdot_3_9(t, r, gamma, delta, p):
    """Claimed (3.10): -k1 r^2 cos^2 gamma - k2 tan^2 gamma."""
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] * np.tan(gamma) ** 2


# ----------------------------------------------------------------------------- (3.13) printed | corrected
# gh = gamma/rho(t); sin(gamma)/sin(gh) -> rho at gamma = 0. The two laws differ in one place:
# the bracket holds tan(gamma)/rho as printed, tan(gh)/rho in the correction.

def law_3_13(t, r, gamma, delta, p):
    """Time-varying bound on gamma (3.13), *as printed*.

    v = k1 r cos(gamma)
    omega = k2 tan(gh) + gamma alpha + k1 rho (k3 delta + tan(gamma)/rho) cos(gamma) cos(gh) sin(gamma)/sin(gh)

    Finding: with ``tan(gamma)`` in the bracket, V' = (3.14) + k1 sin(gamma)cos(gamma)(tan gh - tan gamma)/rho,
    positive for some poses once rho < 1. See ``3.13c``.
    """
    rh, al, gh = _gamma_hat(t, gamma, p)
    w = (p["k2"] * np.tan(gh) + gamma * al
         + p["k1"] * rh * (p["k3"] * delta + np.tan(gamma) / rh) * np.cos(gamma) * np.cos(gh) * sin_ratio(gamma, rh))
    return p["k1"] * r * np.cos(gamma), w


def law_3_13c(t, r, gamma, delta, p):
    """Corrected (3.13): ``tan(gamma)/rho`` replaced by ``tan(gh)/rho`` in the bracket.

    This is what (C.22) gives when the cross term (k3 delta + tan(gh)/rho) sin(gamma) v/r is
    cancelled; with it V' equals (3.14) exactly.
    """
    rh, al, gh = _gamma_hat(t, gamma, p)
    w = (p["k2"] * np.tan(gh) + gamma * al
         + p["k1"] * rh * (p["k3"] * delta + np.tan(gh) / rh) * np.cos(gamma) * np.cos(gh) * sin_ratio(gamma, rh))
    return p["k1"] * r * np.cos(gamma), w


def V_3_13(t, r, gamma, delta, p):
    """V = r^2/2 - ln cos(gamma/rho) + k3 delta^2/2 (3.12)."""
    _, _, gh = _gamma_hat(t, gamma, p)
    return 0.5 * r**2 - np.log(np.cos(gh)) + 0.5 * p["k3"] * delta**2


def Vdot_3_13(t, r, gamma, delta, p):
    """Claimed (3.14): -k1 r^2 cos^2 gamma - (k2/rho) tan^2(gamma/rho)."""
    rh, _, gh = _gamma_hat(t, gamma, p)
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] / rh * np.tan(gh) ** 2


# ----------------------------------------------------------------------------- (3.16) printed | corrected
# The correction changes k3 -> 1 in the alpha_r term of v, and adds one term to omega.

def law_3_16(t, r, gamma, delta, p):
    """Prescribed performance on r and a time-varying bound on gamma (3.16), *as printed*.

    v = k1 cos(gamma) eps J + k3 alpha_r r cos(gamma)
    omega = k2 tan(gh) + alpha_g gamma + rho_g (k3 delta + tan(gh)/rho_g)(k1 J eps/r + alpha_r) cos(gh) cos(gamma) sin(gamma)/sin(gh)

    Finding: V' = (3.17) + alpha_r eps J r (1 - k3 cos^2 gamma)
    + (k3 - 1) alpha_r (k3 delta + tan(gh)/rho_g) sin(gamma) cos(gamma): the k3 in v does not
    match the plain alpha_r in omega, and the eps J alpha_r r left by v is never cancelled. See ``3.16c``.
    """
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    _, al_r, eps, J, eoe = _pp_r(t, r, p["rho0_r"], p["rho_inf_r"], p["l_r"], p["M_r"])
    rg, al_g, gh = _gamma_hat(t, gamma, p, "_g")
    c = np.cos(gamma)
    ratio = sin_ratio(gamma, rg)
    v = k1 * c * eps * J + k3 * al_r * r * c
    w = (k2 * np.tan(gh) + al_g * gamma
         + rg * (k3 * delta + np.tan(gh) / rg) * (k1 * J * eoe + al_r) * np.cos(gh) * c * ratio)
    return v, w


def law_3_16c(t, r, gamma, delta, p):
    """Corrected (3.16): V' equals (3.17) exactly.

    v = k1 cos(gamma) eps J + alpha_r r cos(gamma) (k3 -> 1, matching the alpha_r of omega), and
    omega gains rho_g eps J alpha_r r sin^2(gamma) cos(gh)/sin(gh), which cancels the
    eps J alpha_r r sin^2(gamma) the alpha_r part of v leaves in V'; it tends to 0 at gamma = 0.
    """
    k1, k2, k3 = p["k1"], p["k2"], p["k3"]
    _, al_r, eps, J, eoe = _pp_r(t, r, p["rho0_r"], p["rho_inf_r"], p["l_r"], p["M_r"])
    rg, al_g, gh = _gamma_hat(t, gamma, p, "_g")
    c = np.cos(gamma)
    ratio = sin_ratio(gamma, rg)
    v = k1 * c * eps * J + al_r * r * c
    w = (k2 * np.tan(gh) + al_g * gamma
         + rg * (k3 * delta + np.tan(gh) / rg) * (k1 * J * eoe + al_r) * np.cos(gh) * c * ratio)
    w = w + rg * eps * J * al_r * r * np.sin(gamma) * ratio * np.cos(gh)
    return v, w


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


# ----------------------------------------------------------------------------- chapter 4
# u = (u1, u2) of (4.1): v = v_d cos e3 - u1, omega = omega_d - u2 with omega_d = 0.

def _gains_4_2(vd, p):
    """(k1, k2bar, k3): constants, or with the oscillator the schedule (4.10)-(4.11),
    k1 = k3 = 2 zeta sqrt(b) |v_d|, k2bar = b (omega_d = 0)."""
    if "zeta" in p:
        k = 2.0 * p["zeta"] * np.sqrt(p["b"] * vd * vd)
        return k, p["b"], k
    return p["k1"], p["k2bar"], p["k3"]


def law_4_2(t, e1, e2, e3, vd, p):
    """Time-varying (Samson-type) law (4.1)-(4.2): u1 = -k1 e1, u2 = -k2bar v_d (sin e3/e3) e2 - k3 e3."""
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
    """Pendulum-like Lyapunov function (4.12), law (4.13): u1 = -k1 e1, u2 = -v_d e2/k3 - sin e3."""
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
    """Constant bound rho_bar on e3 (4.20), eh = e3/rho_bar, sin(e3)/sin(eh) -> rho_bar at e3 = 0.

    u1 = -k1 e1; u2 = -(k2 rho_bar/k3) v_d e2 (cos eh/sin eh) sin e3 - tan eh.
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
    """Time-varying bound rho(t) on e3 (4.23), eh = e3/rho(t).

    u1 = -k1 e1; u2 = -e3 alpha - (k2 rho/k3) v_d e2 (cos eh/sin eh) sin e3 - tan eh.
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


# ============================================================================= registry entries
# Each entry holds everything about its law. ``integrator``: (method, rtol, measured error) per
# reference (pputils.registry.Law); ``gain_ranges``: the Monte Carlo boxes, inside the ranges the
# thesis states; ``turtlesim_t_final``: ours, the thesis does not say. tests/test_pputils.py fails,
# naming the law, when an entry lacks one of its companions.

#: xi(0): the component of the vector to the goal along the initial heading
XI0_DEFAULT = FromStart(lambda c0: c0["xi0"], "the distance to the goal along the initial heading")
#: rho0 of the bound on gamma or e3: the largest the barrier allows, pi/2
RHO0_MAX = 0.5 * np.pi


def _r0_times(f):
    return FromStart(lambda c0: f * c0["r"], f"{f:g} r(0)")


def _times(f, name):
    return Derived(lambda p: f * p[name], f"{f:g} {name}")


def heating_defaults(k4: float = 1.0, k5: float = 50.0) -> dict:
    """Parameters of the heating function (4.4): k4, k5 and x_d(0) = 0."""
    return {"k4": k4, "k5": k5, "xd0": 0.0}


def oscillator_defaults(kd, kn2) -> dict:
    """Parameters of the oscillator (4.8)-(4.9): x_d(0) = x(0) in the goal frame, v_d(0) = 0."""
    return {"kd": kd, "kn2": kn2, "xd0": FromStart(lambda c0: c0["xg"], "x(0) in the goal frame"), "vd0": 0.0}


def _checks_dfl(p):
    checks.gains(p, ("kd1", "kd2", "keps1", "keps2"), "(2.18)")
    checks.performance(p)
    checks.M(p["M"])


def _checks_3_5(p):
    checks.gains(p, ("k1", "k2", "k3"), "(3.5)")
    if p["k3"] < 1:
        raise ValueError(f"k3 = {p['k3']:g} must be >= 1: (3.6) is non-positive only for k3 >= 1")
    checks.performance(p)
    checks.M(p["M"])


def _checks_3_13(p):
    checks.gains(p, ("k1", "k2", "k3"), "(3.13)")
    checks.performance(p, eq="(3.11)")


def _checks_3_16(p):
    checks.gains(p, ("k1", "k2", "k3"), "(3.16)")
    checks.performance(p, "_r")
    checks.performance(p, "_g", eq="(3.11)")
    checks.M(p["M_r"], "M_r")


def _checks_tv(names, eq):
    def check(p):
        if "zeta" in p:
            checks.unit_interval(p["zeta"], "zeta", "(4.11)", closed=False)
            checks.gains(p, ("b",), "(4.11)")
        else:
            checks.gains(p, names, eq)
        if "rho_bar" in p:
            checks.unit_interval(p["rho_bar"], "rho_bar", "(4.19): the bound (pi/2) rho_bar on |e3| must not "
                                 "pass pi/2")
        if "rho0" in p:
            checks.performance(p, eq="(4.22)")
    return check


def _bounds_r(t, p, s=""):
    rh = pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return -p["M" + s] * rh, rh


def _bounds_gamma_tv(t, p, s=""):
    b = HALF_PI * pf.rho(t, p["rho0" + s], p["rho_inf" + s], p["l" + s])
    return -b, b


def _bounds_dfl(t, p):
    return {name: pf.bounds(t, p["rho0"], p["rho_inf"], p["l"], p["M"], 1.0 if s >= 0 else -1.0)
            for name, s in (("ex", p["sx"]), ("ey", p["sy"]))}


register(Law(key="2.17", title="DFL with a PD law on x, y (no bounds)", family="dfl",
             control=dfl_2_17, lyapunov=V_2_17, vdot_claim=Vdot_2_17,
             equations={"law": "(2.17)", "lyapunov": "ours", "claim": "ours"},
             defaults={"none": {"kp1": 1.0, "kp2": 1.0, "kd1": 2.0, "kd2": 2.0, "xi0": XI0_DEFAULT}},
             t_final={"none": 15.0}, checks=lambda p: checks.gains(p, ("kp1", "kp2", "kd1", "kd2"), "(2.17)"),
             regulates_heading=False,
             note="Baseline for (2.19); the thesis gives no Lyapunov function for it, this one is ours.",
             integrator={"none": ("DOP853", 1e-8, 1.4e-7)}))
register(Law(key="2.19", title="DFL with prescribed performance on x and y", family="dfl",
             control=dfl_2_19, lyapunov=V_2_19, vdot_claim=Vdot_2_19,
             equations={"law": "(2.19)", "lyapunov": "(2.20)", "claim": "(2.21)", "bound": "(2.2)"},
             defaults={"none": {"kd1": 2.0, "kd2": 2.0, "keps1": 1.0, "keps2": 1.0,
                                "rho0": FromStart(lambda c0: c0["dfl_rho0"], "2 max(|x(0)|, |y(0)|) in the goal frame"),
                                "rho_inf": 0.05, "l": 1.0, "M": 0.5, "xi0": XI0_DEFAULT}},
             t_final={"none": 15.0}, bounds=_bounds_dfl, checks=_checks_dfl, claim_holds=False,
             regulates_heading=False,
             note="V' = -(e'+alpha e)^T K_v (e'+alpha e) <= 0: the printed (2.21) drops -2 alpha e'^T K_v e; "
                  "the law is fine and needs no correction.",
             integrator={"none": ("DOP853", 1e-10, 5.2e-8)},
             gain_ranges={"none": {"kd1": (0.5, 5, "log"), "kd2": (0.5, 5, "log"), "keps1": (0.2, 5, "log"),
                                   "keps2": (0.2, 5, "log"), "l": (0.3, 3, "log"), "rho_inf": (0.01, 0.2, "log"),
                                   "M": (0.05, 1, "lin")}}))
register(Law(key="3.3", title="polar-coordinate law (Aicardi et al.)", family="polar",
             control=law_3_3, lyapunov=V_3_3, vdot_claim=Vdot_3_3,
             equations={"law": "(3.3)", "lyapunov": "section 3.1", "claim": "section 3.1"},
             defaults={"none": {"k1": 1.0, "k2": 3.0, "k3": 2.0}}, t_final={"none": 12.0},
             checks=lambda p: checks.gains(p, ("k1", "k2", "k3"), "(3.3)"),
             integrator={"none": ("DOP853", 1e-8, 1.4e-7)}, turtlesim_t_final=12.0))
register(Law(key="3.5", title="prescribed performance on the distance r", family="polar",
             control=law_3_5, lyapunov=V_3_5, vdot_claim=Vdot_3_5,
             equations={"law": "(3.5)", "lyapunov": "(3.4)", "claim": "(3.6)", "bound": "(2.2)"},
             defaults={"none": {"k1": 0.02, "k2": 20.0, "k3": 2.0, "rho0": _r0_times(2.0), "rho_inf": 0.01,
                                "l": 3.0, "M": 0.1}},
             t_final={"none": 8.0}, bounds=lambda t, p: {"r": _bounds_r(t, p)}, checks=_checks_3_5,
             integrator={"none": ("DOP853", 1e-7, 2.0e-7)},
             gain_ranges={"none": {"k1": (0.01, 1, "log"), "k2": (1, 30, "log"), "k3": (1, 6, "lin"),
                                   "l": (0.5, 5, "log"), "rho_inf": (0.005, 0.1, "log"), "M": (0.05, 1, "lin")}},
             turtlesim_t_final=4.0))
register(Law(key="3.9", title="log-cos barrier keeping gamma in (-pi/2, pi/2)", family="polar",
             control=law_3_9, lyapunov=V_3_9, vdot_claim=Vdot_3_9,
             equations={"law": "(3.9)", "lyapunov": "(3.8)", "claim": "(3.10)", "bound": "(3.8)"},
             defaults={"none": {"k1": 1.0, "k2": 3.0, "k3": 2.0}}, t_final={"none": 12.0},
             bounds=lambda t, p: {"gamma": (-HALF_PI + 0 * t, HALF_PI + 0 * t)},
             checks=lambda p: checks.gains(p, ("k1", "k2", "k3"), "(3.9)"),
             integrator={"none": ("LSODA", 1e-7, 1.0e-7)},
             gain_ranges={"none": {"k1": (0.3, 3, "log"), "k2": (0.5, 10, "log"), "k3": (0.5, 8, "log")}}))
_D313 = {"none": {"k1": 1.0, "k2": 0.05, "k3": 7.0, "rho0": RHO0_MAX, "rho_inf": 0.1, "l": 2.0}}
_G313 = {"none": {"k1": (0.3, 3, "log"), "k2": (0.02, 2, "log"), "k3": (1, 10, "log"),
                  "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"), "l": (0.5, 4, "log")}}
register(Law(key="3.13", title="time-varying bound on gamma (as printed)", family="polar",
             control=law_3_13, lyapunov=V_3_13, vdot_claim=Vdot_3_13,
             equations={"law": "(3.13)", "lyapunov": "(3.12)", "claim": "(3.14)", "bound": "(3.12)"},
             defaults=_D313, t_final={"none": 30.0}, bounds=lambda t, p: {"gamma": _bounds_gamma_tv(t, p)},
             checks=_checks_3_13, claim_holds=False,
             note="tan(gamma) in the bracket should be tan(gamma/rho): see 3.13c.",
             integrator={"none": ("DOP853", 1e-8, 1.1e-7)}, gain_ranges=_G313, turtlesim_t_final=15.0))
register(Law(key="3.13c", title="time-varying bound on gamma (corrected)", family="polar",
             control=law_3_13c, lyapunov=V_3_13, vdot_claim=Vdot_3_13,
             equations={"law": "(3.13) corrected", "lyapunov": "(3.12)", "claim": "(3.14)", "bound": "(3.12)"},
             defaults=_D313, t_final={"none": 30.0}, bounds=lambda t, p: {"gamma": _bounds_gamma_tv(t, p)},
             checks=_checks_3_13, note="tan(gamma)/rho replaced by tan(gamma/rho)/rho in omega.",
             integrator={"none": ("DOP853", 1e-7, 5.2e-8)}, gain_ranges=_G313, turtlesim_t_final=15.0))
_D316 = {"none": {"k1": 1.0, "k2": 20.0, "k3": 2.0, "rho0_g": RHO0_MAX, "rho_inf_g": 0.01, "l_g": 4.0,
                  "rho0_r": _r0_times(2.0), "rho_inf_r": 0.01, "l_r": 3.0, "M_r": 0.1}}
_G316 = {"none": {"k1": (0.3, 3, "log"), "k2": (2, 30, "log"), "k3": (1, 5, "lin"), "rho0_g": (1.2, np.pi / 2, "lin"),
                  "rho_inf_g": (0.01, 0.2, "log"), "l_g": (1, 5, "log"), "rho_inf_r": (0.005, 0.1, "log"),
                  "l_r": (0.5, 4, "log"), "M_r": (0.05, 1, "lin")}}

_B316 = lambda t, p: {"r": _bounds_r(t, p, "_r"), "gamma": _bounds_gamma_tv(t, p, "_g")}  # noqa: E731

register(Law(key="3.16", title="prescribed performance on r and a time-varying bound on gamma (as printed)",
             family="polar", control=law_3_16, lyapunov=V_3_16, vdot_claim=Vdot_3_16,
             equations={"law": "(3.16)", "lyapunov": "(3.15)", "claim": "(3.17)", "bound": "(3.15), (2.2)"},
             defaults=_D316, t_final={"none": 6.0}, bounds=_B316, checks=_checks_3_16, claim_holds=False,
             note="v and omega do not match; an eps J alpha_r r term is left in V': see 3.16c.",
             integrator={"none": ("LSODA", 1e-7, 2.4e-7)}, gain_ranges=_G316, turtlesim_t_final=3.0))
register(Law(key="3.16c", title="prescribed performance on r and a time-varying bound on gamma (corrected)",
             family="polar", control=law_3_16c, lyapunov=V_3_16, vdot_claim=Vdot_3_16,
             equations={"law": "(3.16) corrected", "lyapunov": "(3.15)", "claim": "(3.17)", "bound": "(3.15), (2.2)"},
             defaults=_D316, t_final={"none": 6.0}, bounds=_B316, checks=_checks_3_16,
             note="k3 alpha_r -> alpha_r in v; omega + rho_g eps J alpha_r r sin^2(gamma) cos(gh)/sin(gh).",
             integrator={"none": ("DOP853", 1e-7, 1.7e-7)}, gain_ranges=_G316, turtlesim_t_final=3.0))

_TV = ("heating", "oscillator")


register(Law(key="4.2", title="time-varying law (Samson type)", family="tv",
             control=law_4_2, lyapunov=V_4_2, vdot_claim=Vdot_4_2,
             equations={"law": "(4.1)-(4.2)", "lyapunov": "(4.6)", "claim": "(4.7)"},
             defaults={"heating": {"k1": 0.5, "k2bar": 2.0, "k3": 1.0, **heating_defaults()},
                       "oscillator": {"zeta": 0.9, "b": 18.0, **oscillator_defaults(0.4, 2.0)}},
             t_final={"heating": 60.0, "oscillator": 30.0}, checks=_checks_tv(("k1", "k2bar", "k3"), "(4.2)"),
             references=_TV,
             integrator={"heating": ("DOP853", 1e-7, 1.7e-7), "oscillator": ("DOP853", 1e-7, 2.1e-7)}))
register(Law(key="4.13", title="pendulum-like Lyapunov function", family="tv",
             control=law_4_13, lyapunov=V_4_13, vdot_claim=Vdot_4_13,
             equations={"law": "(4.13)", "lyapunov": "(4.12)", "claim": "(4.14)"},
             defaults={"heating": {"k1": 0.5, "k3": 1.0, **heating_defaults()},
                       "oscillator": {"k1": 0.5, "k3": 0.1, **oscillator_defaults(0.48, 1.6)}},
             t_final={"heating": 60.0, "oscillator": 30.0}, checks=_checks_tv(("k1", "k3"), "(4.13)"),
             references=_TV, note="Figs 4.3-4.4 also list k2bar, which (4.13) does not contain.",
             integrator={"heating": ("DOP853", 1e-7, 6.6e-8), "oscillator": ("LSODA", 1e-7, 1.0e-7)}))
register(Law(key="4.17", title="log-cos bound on e3", family="tv",
             control=law_4_17, lyapunov=V_4_17, vdot_claim=Vdot_4_17,
             equations={"law": "(4.17)", "lyapunov": "(4.16)", "claim": "(4.18)", "bound": "(4.16)"},
             defaults={"heating": {"k1": 0.5, "k2": 1.0, "k3": 0.1, **heating_defaults()},
                       "oscillator": {"k1": 2.0, "k2": 2.0, "k3": 0.08, **oscillator_defaults(1.0, 2.0)}},
             t_final={"heating": 60.0, "oscillator": 30.0}, bounds=lambda t, p: {"e3": (-HALF_PI + 0 * t, HALF_PI + 0 * t)},
             checks=_checks_tv(("k1", "k2", "k3"), "(4.17)"), references=_TV,
             integrator={"heating": ("DOP853", 1e-9, 1.1e-8), "oscillator": ("DOP853", 1e-8, 1.7e-7)},
             gain_ranges={"heating": {"k1": (0.2, 2, "log"), "k2": (0.5, 3, "log"), "k3": (0.05, 0.5, "log"),
                                      "k4": (0.3, 3, "log"), "k5": (10, 100, "log")},
                          "oscillator": {"k1": (0.5, 4, "log"), "k2": (0.5, 4, "log"), "k3": (0.04, 0.4, "log"),
                                         "kn2": (0.5, 3, "log"), "kd_frac": (0.1, 0.9, "lin")}}))
register(Law(key="4.20", title="constant bound rho_bar on e3", family="tv",
             control=law_4_20, lyapunov=V_4_20, vdot_claim=Vdot_4_20,
             equations={"law": "(4.20)", "lyapunov": "(4.19)", "claim": "(4.21)", "bound": "(4.19)"},
             defaults={"heating": {"rho_bar": 0.5, "k1": 1.0, "k2": 5.0, "k3": 0.1, **heating_defaults()},
                       # Fig 4.10: kd = 0.2 rho_bar, kn2 = 0.4 rho_bar
                       "oscillator": {"rho_bar": 0.5, "k1": 2.0, "k2": 3.0, "k3": 0.7,
                                      **oscillator_defaults(_times(0.2, "rho_bar"), _times(0.4, "rho_bar"))}},
             t_final={"heating": 60.0, "oscillator": 60.0},
             bounds=lambda t, p: {"e3": (-HALF_PI * p["rho_bar"] + 0 * t, HALF_PI * p["rho_bar"] + 0 * t)},
             checks=_checks_tv(("k1", "k2", "k3"), "(4.20)"), references=_TV,
             integrator={"heating": ("DOP853", 1e-8, 3.8e-8), "oscillator": ("DOP853", 1e-8, 1.6e-7)},
             gain_ranges={"heating": {"k1": (0.3, 3, "log"), "k2": (1, 10, "log"), "k3": (0.05, 0.5, "log"),
                                      "rho_bar": (0.4, 1, "lin"), "k4": (0.3, 3, "log"), "k5": (10, 100, "log")},
                          "oscillator": {"k1": (0.5, 4, "log"), "k2": (1, 6, "log"), "k3": (0.2, 2, "log"),
                                         "rho_bar": (0.4, 1, "lin"), "kn2": (0.1, 2, "log"),
                                         "kd_frac": (0.05, 0.9, "lin")}}))
register(Law(key="4.23", title="time-varying bound rho(t) on e3", family="tv",
             control=law_4_23, lyapunov=V_4_23, vdot_claim=Vdot_4_23,
             equations={"law": "(4.23)", "lyapunov": "(4.22)", "claim": "(4.24)", "bound": "(4.22)"},
             defaults={"heating": {"rho0": RHO0_MAX, "rho_inf": 0.1, "l": 3.0, "k1": 10.0, "k2": 50.0, "k3": 0.1,
                                   **heating_defaults(0.8, 70.0)},
                       # Fig 4.13's caption: kd = 0.8 rho0, kn2 = 1.6 rho0
                       "oscillator": {"rho0": RHO0_MAX, "rho_inf": 0.1, "l": 3.0, "k1": 7.0, "k2": 15.0, "k3": 0.4,
                                      **oscillator_defaults(_times(0.8, "rho0"), _times(1.6, "rho0"))}},
             t_final={"heating": 60.0, "oscillator": 30.0}, bounds=lambda t, p: {"e3": _bounds_gamma_tv(t, p)},
             checks=_checks_tv(("k1", "k2", "k3"), "(4.23)"), references=_TV,
             note="Defaults are the captions of Figs 4.12-4.13; the text of section 4.4.2 gives other gains.",
             integrator={"heating": ("LSODA", 1e-7, 1.0e-7), "oscillator": ("DOP853", 1e-8, 1.6e-8)},
             gain_ranges={"heating": {"k1": (2, 15, "log"), "k2": (8, 60, "log"), "k3": (0.05, 0.5, "log"),
                                      "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"),
                                      "l": (1, 4, "log"), "k4": (0.3, 1.5, "log"), "k5": (30, 100, "log")},
                          "oscillator": {"k1": (2, 10, "log"), "k2": (5, 30, "log"), "k3": (0.1, 1, "log"),
                                         "rho0": (1.2, np.pi / 2, "lin"), "rho_inf": (0.05, 0.3, "log"),
                                         "l": (1, 4, "log"), "kn2": (0.5, 3, "log"), "kd_frac": (0.1, 0.9, "lin")}}))

#: Settings printed in the *text* of section 4.4.2 for Figs 4.12-4.13 (the captions differ).
TEXT_SETTINGS_4_23 = {
    "heating": {"k1": 2.0, "k2": 8.5, "k3": 0.2, "k4": 0.5 / RHO0_MAX, "k5": 50.0},
    "oscillator": {"k1": 2.0, "k2": 8.5, "k3": 0.2, "kd": 0.5, "kn2": 1.0},
}

__all__ = [name for name in dir() if name.startswith(("dfl_", "law_", "V_", "Vdot_"))] + ["TEXT_SETTINGS_4_23"]
