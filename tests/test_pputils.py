"""Tests of the pputils foundation: laws, simulator, error handling, singular limits, CLI."""
from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import pputils
from pputils import LAWS, BoundViolation, SimulationError, simulate
from pputils import kinematics as kin

from pputils import performance as pf
from pputils.families import closed_loop
from pputils.simulation import prepare, rhs as _rhs

Q0 = (-1.0, -1.0, 0.0)
CASES = pputils.registry.cases()
IDS = [f"{k}-{r or 'none'}" for k, r in CASES]


def missing_companions(law) -> list[str]:
    """What a registry entry lacks, as phrases naming it (empty when complete): per reference its
    defaults, t_final and integrator, and with bounds its Monte Carlo ``gain_ranges``."""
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


@pytest.fixture(scope="module")
def thesis_runs():
    """One run of every law (and reference) at its thesis settings from (-1, -1, 0)."""
    return {(k, r): simulate(k, Q0, reference=r) for k, r in CASES}


# ----------------------------------------------------------------------------- registry

def test_registry_has_every_key_of_the_catalogue():
    expected = {"2.19", "3.3", "3.5", "3.9", "3.13", "3.16", "4.2", "4.13", "4.17", "4.20", "4.23"}
    assert expected <= set(LAWS)
    # a printed law whose claim fails has a corrected twin whose claim holds
    for key, law in LAWS.items():
        if not law.claim_holds and law.family != "dfl":
            assert LAWS[key + "c"].claim_holds
    for key in ("4.2", "4.13", "4.17", "4.20", "4.23"):
        assert LAWS[key].references == ("heating", "oscillator")


@pytest.mark.parametrize("key", list(LAWS))
def test_registry_entry_has_every_companion(key):
    """Issue 13: an entry without its integrator choice, Monte Carlo ranges or symbolic spec fails, naming the law."""
    from pputils.verification import symbolic
    missing = missing_companions(LAWS[key])
    specs = symbolic._specs()
    if key not in specs:
        missing.append("a symbolic spec in pputils.verification.symbolic")
    elif specs[key].family != LAWS[key].family:
        missing.append(f"a symbolic spec of its family {LAWS[key].family!r} (it has {specs[key].family!r})")
    assert not missing, f"law {key} lacks: " + "; ".join(missing)


def test_an_entry_without_companions_is_caught():
    bare = dataclasses.replace(LAWS["4.23"], key="9.9", integrator={"heating": ("DOP853", 1e-8, 0.0)},
                               gain_ranges={})
    missing = missing_companions(bare)
    assert sorted(missing) == ["Monte Carlo gain_ranges for reference 'heating' (the law has bounds)",
                               "Monte Carlo gain_ranges for reference 'oscillator' (the law has bounds)",
                               "integrator for reference 'oscillator'"]


def test_the_monte_carlo_tools_take_every_bounded_case_and_refuse_the_others():
    """Each registry case with a performance bound gets seeded feasible starts from the Monte Carlo
    sampler (which the certificates and the appendix use); a case without one is refused, saying so."""
    from pputils.verification import montecarlo as mc
    for key, ref in CASES:
        if LAWS[key].bounds is None:
            with pytest.raises(ValueError, match=f"law {key} guarantees no performance bound"):
                mc.certify(key, 2, 0, ref)
        else:
            q, acceptance = mc.sample_poses(key, 3, 0, ref)
            assert q.shape == (3, 3) and 0 < acceptance <= 1, (key, ref)
            for pose in q:  # each start is feasible: a run from it begins inside the bounds
                simulate(key, tuple(pose), reference=ref, t_final=0.05)


def test_the_integrator_table_is_read_only():
    with pytest.raises(TypeError):
        pputils.simulation.INTEGRATOR[("3.3", None)] = ("RK45", 1e-3, 0.0)


def test_family_table_covers_every_law():
    for key, law in LAWS.items():
        fam = pputils.families.FAMILIES[pputils.get_law(law).family]
        res_coords = set(fam.coordinates)
        assert set(fam.lyapunov_args) <= res_coords and set(fam.claim_args) <= res_coords
        assert set(fam.events) <= set(pputils.families.EVENTS), key


# ----------------------------------------------------------------------------- convergence

#: time to reach the pose tolerance 0.01 (README's criterion), measured at the thesis settings;
#: None where the law does not get there within its default horizon, with the error reached instead
MAX_FINAL_ERROR = {
    # the heating-function laws converge slowly (the thesis says so in chapter 6): measured final
    # pose errors at t = 60 s are 0.068 (4.2), 0.11 (4.13), 0.020 (4.17), 0.027 (4.20), 0.10 (4.23)
    ("4.2", "heating"): 0.08, ("4.13", "heating"): 0.12, ("4.17", "heating"): 0.03,
    ("4.20", "heating"): 0.03, ("4.23", "heating"): 0.11,
    # oscillator runs at the thesis gains, 30-60 s
    ("4.13", "oscillator"): 0.01, ("4.17", "oscillator"): 0.02, ("4.20", "oscillator"): 0.7,
    ("4.23", "oscillator"): 0.45,
}


@pytest.mark.parametrize("key,ref", CASES, ids=IDS)
def test_every_law_reaches_the_goal(thesis_runs, key, ref):
    res = thesis_runs[(key, ref)]
    err = res.goal_error
    assert err[-1] < err[0]
    bound = MAX_FINAL_ERROR.get((key, ref))
    if key == "3.13":
        # finding: the printed (3.13) stops at r = 1e-12 (polar singularity) with the heading
        # still 0.78 rad off and V growing; the corrected 3.13c settles (next tests)
        assert res.time_to_goal(0.01) is None and res.status == "singular"
        return
    if bound is None:
        assert res.time_to_goal(0.01) is not None, res.message
        assert err[-1] < 0.01
    else:
        assert err[-1] < bound, f"final pose error {err[-1]:.3g}"


def test_status_is_goal_for_the_polar_laws(thesis_runs):
    for key in ("3.3", "3.5", "3.9", "3.13c"):
        assert thesis_runs[(key, None)].status == "goal"


def test_printed_3_13_does_not_settle_but_the_corrected_law_does(thesis_runs):
    printed, corrected = thesis_runs[("3.13", None)], thesis_runs[("3.13c", None)]
    assert printed.time_to_goal() is None and printed.goal_error[-1] > 0.5
    assert corrected.time_to_goal() is not None and corrected.goal_error[-1] < 1.01e-3


# ----------------------------------------------------------------------------- Lyapunov

def _numeric_vdot(s, t, y, h=1e-6):
    """dV/dt along the closed loop by central differences of V(t, y(t))."""
    f = _rhs(s)(t, y)

    def V(tt, yy):
        c = closed_loop(s, tt, yy)[3]
        law = s.law
        if law.family == "polar":
            return law.lyapunov(tt, c["r"], c["gamma"], c["delta"], s.p)
        if law.family == "tv":
            return law.lyapunov(tt, c["e1"], c["e2"], c["e3"], s.p)
        return law.lyapunov(tt, c["ex"], c["ey"], c["dex"], c["dey"], s.p)
    return (V(t + h, y + h * f) - V(t - h, y - h * f)) / (2 * h)


def _claim(s, t, y):
    c = closed_loop(s, t, y)[3]
    law = s.law
    if law.family == "polar":
        return law.vdot_claim(t, c["r"], c["gamma"], c["delta"], s.p)
    if law.family == "tv":
        return law.vdot_claim(t, c["e1"], c["e2"], c["e3"], c["vd"], s.p)
    return law.vdot_claim(t, c["ex"], c["ey"], c["dex"], c["dey"], s.p)


def _residuals(key, ref, n=200, seed=0):
    """Largest |numeric V' - claimed V'| over poses and times sampled along and near the thesis run."""
    s = prepare(key, Q0, reference=ref)
    res = simulate(key, Q0, reference=ref)
    rng = np.random.default_rng(seed)
    worst, scale = 0.0, 0.0
    idx = rng.integers(0, max(1, len(res.t) // 2), n)
    for i in idx:
        t = float(res.t[i])
        y = s.y0.copy()
        xg, yg, thg = kin.to_goal_frame(res.x[i], res.y[i], res.theta[i], s.goal)
        y[:3] = [xg, yg, thg]
        for j, name in enumerate({"dfl": ["xi"], "tv": ["xd", "vd"], "polar": []}[s.law.family][: len(y) - 3]):
            y[3 + j] = res.coords[name][i]
        if s.law.family == "tv" and s.reference == "heating":
            y[3:] = [res.coords["xd"][i]]
        if s.law.family == "tv" and s.reference == "oscillator":
            y[3:] = [res.coords["xd"][i], res.coords["vd"][i]]
        num, claim = _numeric_vdot(s, t, y), _claim(s, t, y)
        worst = max(worst, abs(num - claim))
        scale = max(scale, abs(claim))
    return worst, scale


@pytest.mark.parametrize("key,ref", [c for c in CASES if LAWS[c[0]].claim_holds], ids=lambda c: str(c))
def test_claimed_vdot_matches_the_closed_loop(key, ref):
    worst, scale = _residuals(key, ref)
    assert worst <= 1e-5 * max(1.0, scale), (worst, scale)


@pytest.mark.parametrize("key", ["3.13", "3.16", "2.19"])
def test_printed_claims_that_fail(key):
    """Findings: (3.14) for the printed (3.13), (3.17) for the printed (3.16), and (2.21) do not hold."""
    worst, scale = _residuals(key, None)
    assert worst > 1e-3 * max(1.0, scale), (worst, scale)


def test_true_vdot_of_2_19_is_the_full_square():
    """Along (2.19), V' = -(e' + alpha e)^T K_v (e' + alpha e) (the cross term dropped in (2.21))."""
    law = LAWS["2.19"]
    true = dataclasses.replace(law, vdot_claim=pputils.laws.Vdot_2_19_true, claim_holds=True, key="2.19-true")
    pputils.registry.LAWS["2.19-true"] = true
    try:
        worst, scale = _residuals("2.19-true", None)
    finally:
        del pputils.registry.LAWS["2.19-true"]
    assert worst <= 1e-5 * max(1.0, scale)


@pytest.mark.parametrize("key,ref", [c for c in CASES if LAWS[c[0]].claim_holds], ids=lambda c: str(c))
def test_V_is_non_increasing_along_the_trajectory(thesis_runs, key, ref):
    res = thesis_runs[(key, ref)]
    dV = np.diff(res.V)
    assert dV.max() <= 1e-7 * max(1.0, abs(res.V[0])), dV.max()


def test_printed_3_13_lets_V_increase(thesis_runs):
    res = thesis_runs[("3.13", None)]
    assert np.diff(res.V).max() > 1e-3


# ----------------------------------------------------------------------------- bounds

@pytest.mark.parametrize("key,ref", [c for c in CASES if LAWS[c[0]].bounds is not None], ids=lambda c: str(c))
def test_bounds_hold_along_the_trajectory(thesis_runs, key, ref):
    res = thesis_runs[(key, ref)]
    margins = res.margins()
    assert margins, "a bounded law reports its margins"
    for name, m in margins.items():
        assert m["respected"] and m["margin"] > 0, (name, m)
        lo, hi = res.bounds[name]
        assert np.all(res.coords[name] > lo) and np.all(res.coords[name] < hi)


def test_3_16_bounds_in_the_cli_case(thesis_runs):
    res = thesis_runs[("3.16", None)]
    m = res.margins()
    assert set(m) == {"r", "gamma"}
    assert res.perf["rho_r"][0] == pytest.approx(2 * math.sqrt(2))  # rho0_r = 2 r0 (Fig. 3.10)


def _all_finite(res) -> bool:
    arrays = [res.t, res.x, res.y, res.theta, res.v, res.omega, res.V, res.Vdot_claim, *res.coords.values()]
    return all(np.all(np.isfinite(a)) for a in arrays)


def test_bound_violation_is_reported_with_its_time():
    """A law that does not respect a bound it is given is stopped at the crossing, trajectory kept."""
    law = dataclasses.replace(LAWS["3.3"], key="3.3-tight", bounds=lambda t, p: {"gamma": (-0.3 + 0 * t, 0.9 + 0 * t)})
    with pytest.raises(BoundViolation) as info:
        simulate(law, Q0)
    assert info.value.coordinate == "gamma"
    assert 0 < info.value.t < 2.0
    assert "gamma reached its bound" in str(info.value)
    res = info.value.result
    assert res.status == "violated" and _all_finite(res)
    assert res.t[-1] == pytest.approx(info.value.t) and res.t[-2] < info.value.t
    assert res.margins()["gamma"]["margin"] == pytest.approx(0.0, abs=1e-9)
    # on_violation="return": the same trajectory, returned
    back = simulate(law, Q0, on_violation="return")
    assert back.status == "violated" and np.array_equal(back.x, res.x)


def test_non_finite_input_is_an_error():
    law = dataclasses.replace(LAWS["3.3"], key="3.3-nan", control=lambda t, r, g, d, p: (np.nan * r, g))
    with pytest.raises(SimulationError, match="non-finite"):
        simulate(law, Q0)


# ----------------------------------------------------------------------------- no NaN, no hang

def _undefined_past_its_bound(t, r, g, d, p):
    """A custom law that steers gamma up into its bound 0.8 and is NaN past it (sqrt of a negative)."""
    return p["k1"] * r * np.cos(g), -0.5 * g + np.sqrt(0.8 - g)


@pytest.mark.parametrize("method", ["LSODA", "BDF", "Radau", "DOP853", "RK45"])
def test_custom_law_crossing_its_bound_never_returns_nan(method):
    """Issue 13: LSODA used to accept the NaN steps and return a NaN trajectory with status t_final."""
    law = pputils.custom.custom_law(_undefined_past_its_bound, params={"k1": 1.0},
                                  bounds=lambda t, p: {"gamma": (-0.8 + 0 * t, 0.8 + 0 * t)})
    with pytest.raises(SimulationError) as info:
        simulate(law, Q0, method=method)
    assert isinstance(info.value, BoundViolation), str(info.value)
    assert info.value.coordinate == "gamma" and 0 < info.value.t < 1
    res = info.value.result
    assert res is not None and _all_finite(res) and res.status == "violated"
    assert res.t[-1] <= info.value.t + 1e-12
    back = simulate(law, Q0, method=method, on_violation="return")
    assert back.status == "violated" and _all_finite(back)


def test_lsoda_non_finite_step_is_not_kept():
    """A law that turns NaN in the open (no bound): LSODA's NaN step is dropped, never returned."""
    def law_fn(t, r, g, d, p):
        return r * np.cos(g), 3.0 * g + np.where(t > 0.5, np.nan, 0.0)
    law = pputils.custom.custom_law(law_fn)
    for method in ("LSODA", "DOP853"):
        with pytest.raises(SimulationError) as info:
            simulate(law, Q0, method=method)
        assert not isinstance(info.value, BoundViolation)
        assert 0.4 < info.value.t <= 0.6, str(info.value)
        assert info.value.result is not None and _all_finite(info.value.result)
        assert info.value.result.t[-1] <= 0.5 + 1e-9


def test_huge_gain_ends_within_seconds_with_a_clear_error():
    """Issue 13/16: k2 = 1e200 on (3.16) ran for minutes; now a SimulationError naming the cause."""
    for k2 in (1e200, 1e100):  # ended by the stall or step-collapse check (the message says which cause)
        with pytest.raises(SimulationError, match=r"stiff.*k2 = 1e\+(200|100)"):
            simulate("3.16", Q0, k2=k2)


def test_cli_prints_json_or_one_error_line_for_a_huge_gain():
    out = subprocess.run([sys.executable, "-m", "pputils", "simulate", "3.16", "--q0", "-1", "-1", "0",
                          "--set", "k2=1e100"], capture_output=True, text=True, timeout=900)
    if out.returncode == 0:
        json.loads(out.stdout, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    else:
        assert out.returncode == 1 and len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_work_budget_is_enforced_and_named():
    with pytest.raises(SimulationError, match="max_evals = 500") as info:
        simulate("3.3", Q0, max_evals=500)
    assert info.value.result is not None and _all_finite(info.value.result)
    assert info.value.result.status == "failed"


def test_default_budget_is_far_above_every_thesis_run(thesis_runs):
    """MAX_EVALS is at least 10 times the work of every law's thesis run (the largest: 2.19, ~23,000)."""
    used = max(res.extra["n_eval"] for res in thesis_runs.values())
    assert 10 * used <= pputils.simulation.MAX_EVALS, used


@pytest.mark.parametrize("kwargs,match", [
    (dict(law="4.23", q0=Q0, t_final=1e9), r"t_final = 1e\+09 s is over the limit MAX_T_FINAL"),
    (dict(law="4.17", q0=(-1e6, -1e6, 0.0)), r"over the limit MAX_DISTANCE"),
    (dict(law="3.3", q0=Q0, dt=1e-9), r"output samples; at most .* are allowed"),
])
def test_limits_known_up_front_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate(**kwargs)


def test_start_a_hair_inside_a_bound_ends_quickly():
    """e3(0) 1e-15 inside the bound of (4.23): finite result or a SimulationError (stiff or barrier)."""
    b = 0.5 * math.pi * LAWS["4.23"].defaults["heating"]["rho0"]
    try:
        res = simulate("4.23", (0.0, 0.0, -(b - 1e-15)))
        assert _all_finite(res)
    except SimulationError as exc:
        assert "stiff" in str(exc) or "barrier" in str(exc)


# ----------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("kwargs,match", [
    (dict(law="3.5", k3=0.5), r"k3 = 0.5 must be >= 1.*\(3.6\)"),
    (dict(law="3.5", rho0=1.0), r"infeasible initial pose.*r\(0\) = 1.41421.*\(2.2\)"),
    (dict(law="3.5", rho_inf=3.0), r"rho0 = 2.82843 must be > rho_inf = 3"),
    (dict(law="3.5", rho_inf=0.0), r"rho_inf = 0 must be > 0"),
    (dict(law="3.5", M=0.0), r"M = 0.0 must satisfy 0 < M <= 1"),
    (dict(law="3.5", M=1.5), r"M = 1.5 must satisfy"),
    (dict(law="3.5", l=-1.0), r"l = -1 must be > 0"),
    (dict(law="3.3", k1=-1.0), r"k1 = -1.0 must be a positive finite number \(3.3\)"),
    (dict(law="3.3", k2=float("inf")), r"parameter k2 = inf must be finite"),
    (dict(law="3.3", k2="fast"), r"parameter k2 = 'fast' must be a finite real number, got a str"),
    (dict(law="3.3", kx=1.0), r"unknown parameter\(s\) kx for law 3.3"),
    (dict(law="3.9", q0=(1.0, 1.0, 0.0)), r"gamma\(0\) = -2.35619 must lie strictly inside \(-1.5708, 1.5708\) \(3.8\)"),
    (dict(law="3.13", rho0=0.4), r"gamma\(0\) = 0.785398 must lie strictly inside \(-0.628319, 0.628319\) \(3.12\)"),
    (dict(law="3.16", rho0_g=0.4), r"infeasible initial pose for law 3.16: gamma\(0\)"),
    (dict(law="3.16", rho0_r=1.0), r"infeasible initial pose for law 3.16: r\(0\)"),
    (dict(law="3.16", M_r=0.0), r"M_r = 0.0 must satisfy 0 < M_r <= 1"),
    (dict(law="3.16", rho_inf_g=2.0), r"rho0_g = 1.5708 must be > rho_inf_g = 2"),
    (dict(law="4.17", q0=(-1.0, -1.0, 2.0)), r"e3\(0\) = -2 must lie strictly inside \(-1.5708, 1.5708\) \(4.16\)"),
    (dict(law="4.20", rho_bar=0.1, q0=(-1.0, -1.0, 0.3)), r"e3\(0\) = -0.3 .*\(4.19\)"),
    (dict(law="4.23", rho0=0.1, rho_inf=0.05, q0=(-1.0, -1.0, 0.3)), r"e3\(0\) = -0.3 .*\(4.22\)"),
    (dict(law="4.23", reference="oscillator", kd=5.0), r"kd = 5 must be < 2 sqrt\(kn2\).*\(4.8\)"),
    (dict(law="4.2", reference="oscillator", zeta=1.5), r"zeta = 1.5 must be in \(0, 1\) \(4.11\)"),
    (dict(law="4.2", reference="oscillator", xd0=0.0), r"oscillator \(4.9\) at rest"),
    (dict(law="4.2", reference="bogus"), r"reference must be 'heating'"),
    (dict(law="3.3", reference="heating"), r"law 3.3 takes no reference generator"),
    (dict(law="4.2", reference="heating", zeta=0.5), r"unknown parameter\(s\) zeta for law 4.2 with heating"),
    (dict(law="2.19", M=2.0), r"M = 2.0 must satisfy"),
    (dict(law="2.19", q0=(-1.0, 0.0, 0.5 * math.pi)), r"the goal is abeam.*set xi0"),
    (dict(law="2.19", xi0=0.0), r"xi0 = 0.0 must be finite and non-zero"),
    (dict(law="2.19", rho0=0.5), r"infeasible initial pose for law 2.19: ex\(0\) = -1"),
    (dict(law="9.99"), r"unknown law key '9.99'; known keys: 2.17, 2.19"),
    (dict(law="3.3", q0=(0.0, 0.0, 0.3)), r"starts at the goal position \(0, 0\) \(r\(0\) = 0\): the polar coordinates \(3.1\)"),
    (dict(law="3.3", q0=(0.0, float("nan"), 0.3)), r"q0 must be 3 finite numbers"),
    (dict(law="3.3", q0=(0.0, 1.0)), r"q0 must be 3 finite numbers"),
    (dict(law="3.3", t_final=-1.0), r"t_final = -1.0 must be a positive finite number"),
])
def test_bad_input_raises_value_error(kwargs, match):
    kwargs = dict(kwargs)
    law = kwargs.pop("law")
    q0 = kwargs.pop("q0", Q0)
    with pytest.raises(ValueError, match=match):
        simulate(law, q0, **kwargs)


# ----------------------------------------------------------------------------- singular points

def test_eps_over_e_limit_at_zero_matches_E():
    rho_t, M = 1.7, 0.8
    for positive in (True, False):
        at0 = pf.eps_over_e(0.0, rho_t, M, positive)
        assert at0 == pytest.approx(pf.E_limit(rho_t, M), rel=1e-12)
        near = pf.T_b(1e-4 / rho_t, M, positive) / 1e-4
        assert at0 == pytest.approx(near, rel=1e-3)
        # smooth through 0: the series branch and the direct branch agree at the switch
        e = np.array([-2e-6, -5e-7, 5e-7, 2e-6]) * rho_t
        direct = pf.T_b(e / rho_t, M, positive) / e
        assert np.allclose(pf.eps_over_e(e, rho_t, M, positive), direct, rtol=1e-9)


@pytest.mark.parametrize("fn,limit,direct", [
    (pf.sin_over, 1.0, lambda x: np.sin(x) / x),
    (pf.sincos_over, 1.0, lambda x: np.sin(x) * np.cos(x) / x),
    (pf.sin2_over, 0.0, lambda x: np.sin(x) ** 2 / x),
])
def test_ratio_limits(fn, limit, direct):
    assert fn(0.0) == pytest.approx(limit, abs=1e-15)
    for x in (1e-3, -2e-3, 0.3, -1.2):
        assert fn(x) == pytest.approx(direct(x), rel=1e-12, abs=1e-15)
    assert fn(1e-5) == pytest.approx(limit, abs=1e-4)


def test_sin_ratio_tends_to_rho():
    for rho in (0.1, 0.5, 1.0, 1.57):
        assert pf.sin_ratio(0.0, rho) == pytest.approx(rho, rel=1e-14)
        x = 1e-4 * rho
        assert pf.sin_ratio(x, rho) == pytest.approx(np.sin(x) / np.sin(x / rho), rel=1e-10)
        assert pf.sin_ratio(x, rho) == pytest.approx(rho, rel=1e-6)


@pytest.mark.parametrize("key", ["3.3", "3.5", "3.13c", "3.16c"])
def test_polar_laws_are_finite_and_continuous_at_gamma_zero(key):
    s = prepare(key, Q0)
    law, p = s.law, s.p
    v0, w0 = law.control(0.3, 0.5, 0.0, 0.2, p)
    v1, w1 = law.control(0.3, 0.5, 1e-7, 0.2, p)
    assert np.isfinite([v0, w0]).all()
    assert v0 == pytest.approx(v1, abs=1e-5) and w0 == pytest.approx(w1, abs=1e-5)


def test_pp_laws_are_finite_at_r_zero():
    for key in ("3.5", "3.16c"):
        s = prepare(key, Q0)
        v, w = s.law.control(1.0, 0.0, 0.1, 0.2, s.p)
        vn, wn = s.law.control(1.0, 1e-9, 0.1, 0.2, s.p)
        assert np.isfinite([v, w]).all()
        assert w == pytest.approx(wn, rel=1e-6)


@pytest.mark.parametrize("key", ["4.20", "4.23"])
def test_tv_laws_are_continuous_at_e3_zero(key):
    s = prepare(key, Q0, reference="heating")
    u0 = s.law.control(0.5, 0.1, 0.2, 0.0, 0.3, s.p)
    u1 = s.law.control(0.5, 0.1, 0.2, 1e-8, 0.3, s.p)
    assert np.allclose(u0, u1, atol=1e-6)


# ----------------------------------------------------------------------------- kinematics

def test_wrap():
    assert kin.wrap(np.pi) == np.pi
    assert kin.wrap(-np.pi) == np.pi
    assert kin.wrap(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    assert np.allclose(kin.wrap(np.array([0.1, 7.0])), [0.1, 7.0 - 2 * np.pi])


def test_polar_coordinates_of_the_thesis_pose():
    r, g, d = kin.polar(-1.0, -1.0, 0.0)
    assert (r, g, d) == pytest.approx((math.sqrt(2), math.pi / 4, math.pi / 4))


def test_polar_rates_follow_from_the_kinematics():
    """(3.2) agrees with finite differences of (3.1) along (2.1)."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, y, th = rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)
        v, w = rng.uniform(-1, 1), rng.uniform(-1, 1)
        h = 1e-6
        dx, dy, dth = kin.unicycle(th, v, w)
        plus = np.array(kin.polar(x + h * dx, y + h * dy, th + h * dth))
        minus = np.array(kin.polar(x - h * dx, y - h * dy, th - h * dth))
        fd = (plus - minus) / (2 * h)
        r, g, _ = kin.polar(x, y, th)
        assert np.allclose(fd, kin.polar_rates(r, g, v, w), atol=1e-6)


def test_tracking_error_rates_follow_from_the_kinematics():
    """Our error dynamics agree with finite differences; the printed (4.3) sign of e1*omega does not."""
    rng = np.random.default_rng(2)
    worst_printed = 0.0
    for _ in range(20):
        x, y, th, xd = rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1), rng.uniform(-1, 1)
        v, w, vd = rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)
        h = 1e-6
        dx, dy, dth = kin.unicycle(th, v, w)
        plus = np.array(kin.tracking_error(x + h * dx, y + h * dy, th + h * dth, xd + h * vd))
        minus = np.array(kin.tracking_error(x - h * dx, y - h * dy, th - h * dth, xd - h * vd))
        fd = (plus - minus) / (2 * h)
        e1, e2, e3 = kin.tracking_error(x, y, th, xd)
        ours = np.array(kin.tracking_error_rates(e1, e2, e3, v, w, vd))
        assert np.allclose(fd, ours, atol=1e-6)
        printed_e2 = vd * np.sin(e3) + e1 * w
        worst_printed = max(worst_printed, abs(fd[1] - printed_e2))
    assert worst_printed > 0.1


def test_goal_frame_round_trip():
    goal = (9.0, 9.0, 0.7)
    xg, yg, thg = kin.to_goal_frame(5.5, 5.5, 0.1, goal)
    assert kin.from_goal_frame(xg, yg, thg, goal) == pytest.approx((5.5, 5.5, 0.1))


def test_simulation_is_invariant_to_the_goal_frame():
    """Moving and turning start and goal together moves the trajectory with them."""
    goal = (9.0, 9.0, 0.5)
    q0 = kin.from_goal_frame(*Q0, goal)
    a = simulate("3.16c", Q0)
    b = simulate("3.16c", q0, goal=goal)
    assert len(a.t) == len(b.t)
    assert np.allclose(a.r, b.r, atol=1e-6) and np.allclose(a.gamma, b.gamma, atol=1e-6)
    xb, yb, thb = kin.to_goal_frame(b.x, b.y, b.theta, goal)
    assert np.allclose(a.x, xb, atol=1e-6) and np.allclose(a.theta, thb, atol=1e-6)


# ----------------------------------------------------------------------------- result object

def test_result_arrays_and_determinism():
    a = simulate("3.5", Q0)
    b = simulate("3.5", Q0)
    for name in ("t", "x", "y", "theta", "v", "omega", "V", "Vdot_claim"):
        arr = getattr(a, name)
        assert isinstance(arr, np.ndarray) and arr.shape == a.t.shape
        assert np.array_equal(arr, getattr(b, name))
    assert set(a.coords) == {"r", "gamma", "delta"}
    assert a.rho.shape == a.t.shape and "r" in a.bounds
    assert a.r is a.coords["r"]
    assert a.t[0] == 0.0 and np.all(np.diff(a.t) > 0)


def test_summary_is_json_serialisable():
    s = simulate("4.23", Q0, reference="oscillator").summary()
    text = json.dumps(s)
    assert json.loads(text)["bounds"]["e3"]["respected"] is True


def test_dfl_integrator_and_map_back():
    """The DFL law's xi is v, and the map back to (v, omega) reproduces x'' = u1, y'' = u2."""
    s = prepare("2.19", Q0)
    assert s.p["xi0"] == pytest.approx(1.0)  # distance to the goal along the initial heading
    y = s.y0.copy()
    v, w, (a,), c = closed_loop(s, 0.2, y)
    u1, u2 = s.law.control(0.2, c["ex"], c["ey"], c["dex"], c["dey"], s.p)
    th = y[2]
    xdd = a * np.cos(th) - v * w * np.sin(th)
    ydd = a * np.sin(th) + v * w * np.cos(th)
    assert (xdd, ydd) == pytest.approx((u1, u2), rel=1e-12)


# ----------------------------------------------------------------------------- CLI

def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pputils", *args], capture_output=True, text=True, timeout=900)


def test_cli_simulate_3_16_reports_both_bounds(tmp_path):
    csv_path = tmp_path / "run.csv"
    out = _cli("simulate", "3.16", "--q0", "-1", "-1", "0", "--csv", str(csv_path))
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert set(summary["bounds"]) == {"r", "gamma"}
    assert all(b["respected"] and b["margin"] > 0 for b in summary["bounds"].values())
    assert summary["time_to_goal"] is not None and summary["peak_abs_omega"] > 0
    header = csv_path.read_text().splitlines()[0]
    assert header == "t,x,y,theta,v,omega,r,gamma,delta"


def test_cli_set_and_goal():
    out = _cli("simulate", "4.23", "--q0", "8", "8", "0", "--goal", "9", "9", "0", "--reference", "oscillator",
               "--set", "rho0=pi/2", "--set", "k1=7", "--t-final", "5")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert s["params"]["rho0"] == pytest.approx(math.pi / 2) and s["t_end"] == pytest.approx(5.0)


@pytest.mark.parametrize("args,needle", [
    (["simulate", "3.5", "--q0", "-1", "-1", "0", "--set", "k3=0.5"], "k3 = 0.5 must be >= 1"),
    (["simulate", "9.9", "--q0", "-1", "-1", "0"], "unknown law key"),
    (["simulate", "3.9", "--q0", "1", "1"], "expected 3 arguments"),
    (["simulate", "3.9", "--q0", "1", "1", "x"], "not a number"),
    (["simulate", "3.9", "--q0", "-1", "-1", "0", "--set", "k1"], "NAME=VALUE"),
    (["simulate", "3.9", "--q0", "1", "1", "0"], "infeasible initial pose"),
])
def test_cli_bad_input_exits_2_with_one_line(args, needle):
    out = _cli(*args)
    assert out.returncode == 2
    assert needle in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


def test_custom_law_simulates_like_the_registry_law():
    """A student's own function wrapped with custom_law behaves like the registered (3.3)."""
    from pputils import custom_law
    from pputils.laws import law_3_3
    mine = custom_law(law_3_3, params={"k1": 1.0, "k2": 3.0, "k3": 2.0}, t_final=12.0)
    a, b = simulate(mine, Q0), simulate("3.3", Q0)
    assert np.allclose(a.x, b.x) and np.allclose(a.theta, b.theta)
    assert simulate(mine, Q0, k1=2.0).time_to_goal() < b.time_to_goal()
    with pytest.raises(ValueError, match="family must be"):
        custom_law(law_3_3, family="cartesian")


def test_cached_figure_results_are_read_only():
    """Issue 13: an exercise that edits a cached result must not corrupt later figures."""
    pytest.importorskip("matplotlib")
    from pputils.figures import polar, ros
    res = polar.run("3.3")
    with pytest.raises(ValueError):
        res.x[0] = 5.0
    with pytest.raises(TypeError):
        res.params["k1"] = 9.0
    assert polar.run("3.3") is res and res.params["k1"] == 1.0
    log = ros.turtle_run("3.3", t_final=1.0)
    with pytest.raises(ValueError):
        log.theta[:] = 0.0


def test_import_pputils_loads_only_the_core():
    """Issue 13: numpy and scipy only; no plotting, widgets, notebook or symbolic packages."""
    code = ("import sys, pputils; pputils.simulate('3.3', (-1, -1, 0)); "
            "print(sorted({m.split('.')[0] for m in sys.modules} & "
            "{'matplotlib', 'sympy', 'ipywidgets', 'IPython', 'control', 'pandas'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900, check=True)
    assert out.stdout.strip() == "[]"


def test_lyapunov_overflow_is_reported_with_its_time():
    """V overflowing to inf on the output grid is a SimulationError at the first such sample, trajectory kept."""
    def V(t, r, g, d, p):
        return np.where(t > 1.0, np.inf, r)
    law = pputils.custom.custom_law(pputils.laws.law_3_3, params={"k1": 1.0, "k2": 3.0, "k3": 2.0}, lyapunov=V)
    with pytest.raises(SimulationError, match="non-finite value") as info:
        simulate(law, Q0)
    assert info.value.t == pytest.approx(1.01)
    res = info.value.result
    assert res.status == "failed" and _all_finite(res) and res.t[-1] == pytest.approx(1.0)
