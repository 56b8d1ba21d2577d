"""pputils.verification.reach: the bound on the lateral error a chapter-4 reference can still remove.

The bound is a theorem; these tests check its premises (the dissipation inequality, the oscillator's
remaining travel) and that no simulated run ever exceeds it, and that what it proves agrees with
the settings searches (no point it proves unreachable is counted as settled).
"""
from __future__ import annotations

import numpy as np
import pytest

from pputils import LAWS
from pputils.claims import search
from pputils.figures import measures
from pputils.figures import time_varying as ftv
from pputils.verification.reach import dissipation, reach, remaining_travel, residual

CH4 = ("4.2", "4.13", "4.17", "4.20", "4.23")


@pytest.mark.parametrize("law", CH4)
@pytest.mark.parametrize("reference", ["heating", "oscillator"])
def test_no_run_moves_sideways_more_than_the_bound(law, reference):
    """For T on a grid, max_{t >= T} |y(t) - y(T)| <= reach(T): the theorem on the figure's run. The
    trapezoid of the heating case is the only approximation (output grid 0.01 s): 0.1 % slack."""
    res = ftv.run(law, reference)
    B = reach(res)
    ratios = [np.max(np.abs(res.y[i:] - res.y[i])) / B[i] for i in range(0, res.t.size - 1, 20)]
    assert max(ratios) <= 1.001, (law, reference, max(ratios))
    assert max(ratios) > 0.05  # not vacuous: the bound is within a factor 20 of the motion somewhere


@pytest.mark.parametrize("law", CH4)
def test_the_dissipation_is_below_the_verified_vdot(law):
    """V' (the claim, which the verification appendix proves equal to dV/dt along the closed loop)
    <= -a e1^2 - c sin^2 e3 on random states inside the law's bounds, for both references."""
    L, rng = LAWS[law], np.random.default_rng(3)
    n = 4000
    for reference in ("heating", "oscillator"):
        p = ftv.run(law, reference).params
        t = rng.uniform(0, 30, n)
        e1, e2, vd = rng.uniform(-2, 2, (3, n))
        half = L.bounds(t, p)["e3"][1] if L.bounds else np.pi
        e3 = rng.uniform(-0.999, 0.999, n) * half
        a, c, _ = dissipation(law, p, t, vd)
        vdot = L.vdot_claim(t, e1, e2, e3, vd, p)
        assert np.all(vdot <= -a * e1**2 - c * np.sin(e3) ** 2 + 1e-12), (law, reference)


def test_remaining_travel_of_the_oscillator_is_exact():
    from scipy.integrate import solve_ivp
    kd, kn2 = 0.4, 2.0
    for x0, v0 in ((-1.0, 0.0), (0.3, -0.7), (0.0, 1.0)):
        sol = solve_ivp(lambda t, z: [z[1], -kd * z[1] - kn2 * z[0], abs(z[1])], (0, 200), [x0, v0, 0.0],
                        rtol=1e-11, atol=1e-13, method="DOP853")
        assert remaining_travel(x0, v0, kd, kn2) == pytest.approx(sol.y[2, -1], rel=1e-7)


def test_what_the_oscillator_runs_prove():
    """Fig 4.2 reaches the goal (no residual to speak of); Figs 4.4, 4.7, 4.10 and 4.13 stall for ever,
    Fig 4.10 from its start and gains alone. The proven value never exceeds what the run shows."""
    proofs = {law: residual(ftv.run(law, "oscillator")) for law in CH4}
    assert proofs["4.2"]["bound"] < 1e-4
    for law in ("4.13", "4.17", "4.20", "4.23"):
        assert proofs[law]["bound"] > 1e-3, law
    assert proofs["4.20"]["a_priori"] > 0.2 and all(proofs[k]["a_priori"] == 0 for k in ("4.2", "4.13", "4.17", "4.23"))
    assert all(p["bound"] <= p["final_y"] for p in proofs.values())
    with pytest.raises(ValueError, match="heating"):
        residual(ftv.run("4.2", "heating"))


def test_the_settings_searches_agree_with_the_bound():
    """Every oscillator point of the stored searches carries what its run proves; none that the bound
    declares out of reach (a lateral error above the goal tolerance for all time) settled."""
    stored = search.load()
    for key, s in search.SEARCHES.items():
        if s.reference != "oscillator":
            continue
        rows = [r for r in stored[key] if r["tail"] is not None]
        assert rows and all("residual" in r for r in rows), key
        assert not [r for r in rows if r["ok"] and r["residual"] > measures.GOAL_TOL], key
        assert any(r["residual"] > measures.GOAL_TOL for r in rows), key  # the check is not vacuous


@pytest.mark.parametrize("law", CH4)
def test_the_heating_function_gives_no_law_a_linear_lateral_rate(law):
    """e2' has no linear part at the goal: the premise of 'no gains make the convergence exponential'."""
    from pputils.verification.symbolic import lateral_linear_part
    assert lateral_linear_part(law) == (0, 0, 0, 0)


def test_the_linear_part_is_found_where_there_is_one(monkeypatch):
    """The same computation on a rate with terms linear in e2 and x_d returns their coefficients."""
    import sympy as sp

    from pputils.verification import symbolic as S
    xd = sp.Symbol("x_d", real=True)
    fake = S.vd * sp.sin(S.e3) - 2 * S.e2 + 3 * xd + S.e1 * S.e2
    monkeypatch.setattr(S, "_closed_loop", lambda spec: ((), (0, fake)))
    assert S.lateral_linear_part("4.2") == (0, -2, 0, 3)
    with pytest.raises(ValueError, match="not a chapter-4"):
        S.lateral_linear_part("3.3")


def test_decay_exponent_of_a_power_law():
    from types import SimpleNamespace

    from pputils.verification.reach import decay_exponent
    t = np.linspace(0.0, 400.0, 40001)
    res = SimpleNamespace(t=t, goal_error=0.3 / np.sqrt(np.maximum(t, 1.0)))
    d = decay_exponent(res)
    assert d["p"] == pytest.approx(0.5, rel=1e-9) and d["p_last"] == pytest.approx(0.5, rel=1e-9)
    assert [w[0] for w in d["windows"]] == [25.0, 50.0, 100.0, 200.0]
    assert d["t_tol"] == pytest.approx((0.3 / 0.01) ** 2, rel=1e-9)   # 0.3 T^-1/2 = 0.01 at T = 900
    with pytest.raises(ValueError, match="at least 4 start"):
        decay_exponent(SimpleNamespace(t=t[t <= 90.0], goal_error=res.goal_error[t <= 90.0]))


def test_the_heating_runs_converge_as_a_power_of_time():
    """Every chapter-4 law with the heating function: the peak error over [T, 2T] falls from window to
    window (it converges), at a pace between T^-0.2 and T^-1 over 25-400 s."""
    from pputils.claims import ledger
    from pputils.verification.reach import decay_exponent
    for law in CH4:
        d = decay_exponent(ftv.run(law, "heating", t_final=ledger.HEATING_HORIZON))
        peaks = [w[1] for w in d["windows"]]
        assert all(b < a for a, b in zip(peaks, peaks[1:])), (law, peaks)
        assert 0.2 < d["p"] < 1.0 and 0.2 < d["p_last"] < 1.0, (law, d)
