"""Every kind of check of the claims ledger can give each of its verdicts.

tests/test_claims.py pins today's verdicts; here each kind of check is fed runs (or a term,
or a pair of starts) for which it must give the other verdict, so that no verdict of the
ledger is unreachable. The claim functions are called as the ledger registered them, with
the run accessors of :mod:`pputils.claims.ledger` swapped for the test.
"""
import numpy as np
import pytest

import pputils
from pputils.claims import FAILS, HOLDS, QUALIFIED, ledger
from pputils.figures import polar
from pputils.figures import time_varying as ftv


class Swap:
    """A figure module with some of its run functions replaced."""

    def __init__(self, module, **replaced):
        self._module, self._replaced = module, replaced

    def __getattr__(self, name):
        return self._replaced[name] if name in self._replaced else getattr(self._module, name)


def verdict(claim_id: str) -> str:
    return ledger.evaluate(claim_id).verdict


@pytest.fixture
def polar_runs(monkeypatch):
    """``polar_runs(run_3_2=..., ...)``: the ledger's chapter-3 runs, some replaced."""
    def swap(**replaced):
        monkeypatch.setattr(ledger, "_fp", lambda: Swap(polar, **replaced))
    return swap


@pytest.fixture
def tv_runs(monkeypatch):
    """``tv_runs({(law, ref): run})``: the ledger's chapter-4 figure runs, some replaced."""
    def swap(replaced: dict):
        monkeypatch.setattr(ledger, "_tv", lambda law, ref: replaced.get((law, ref)) or ftv.run(law, ref))
    return swap


def crossing_run():
    """Law (3.3) under a bound on r it does not enforce (r < 1.5 - t): the run is returned at the crossing."""
    def aicardi(t, r, gamma, delta, p):
        v = p["k1"] * r * np.cos(gamma)
        return v, p["k2"] * gamma + p["k1"] * pputils.performance.sincos_over(gamma) * (gamma + p["k3"] * delta)
    law = pputils.custom_law(aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0},
                             bounds=lambda t, p: {"r": (-1.0, 1.5 - t)}, key="test-crossing")
    return pputils.simulate(law, (-1.0, -1.0, 0.0), on_violation="return")


def test_settling_check_fails_on_a_run_cut_short(polar_runs):
    assert verdict("3.2/converge") == HOLDS
    polar_runs(run_3_2=lambda: polar.run("3.3", t_final=1.0))
    assert verdict("3.2/converge") == FAILS


def test_comparison_check_fails_with_the_runs_swapped(polar_runs):
    assert verdict("3.3/faster") == HOLDS
    polar_runs(run_3_3=polar.run_3_2, run_3_2=polar.run_3_3)
    assert verdict("3.3/faster") == FAILS


def test_bound_check_fails_on_a_run_that_crosses(polar_runs):
    res = crossing_run()
    assert res.status == "violated" and not ledger._all_respected(res)
    assert verdict("3.4/bound") == HOLDS
    polar_runs(run_3_3=lambda: res)
    assert verdict("3.4/bound") == FAILS


def test_lyapunov_increase_check_fails_where_V_increases(polar_runs):
    assert verdict("3.6/Vdot") == HOLDS
    polar_runs(run_3_3=lambda: polar.run_3_8(corrected=False))   # (3.13) as printed: V increases
    assert verdict("3.6/Vdot") == FAILS


def test_natural_path_check_fails_on_an_oscillating_run(polar_runs):
    assert verdict("3.2/natural") == HOLDS
    polar_runs(run_3_2=lambda: ftv.run("4.2", "heating"))
    assert verdict("3.2/natural") == FAILS


def test_vanish_check_fails_while_the_inputs_still_move(polar_runs):
    assert verdict("3.3/inputs-vanish") == HOLDS
    polar_runs(run_3_3=lambda: polar.run("3.5", t_final=0.3))
    assert verdict("3.3/inputs-vanish") == FAILS


def test_cause_checks_fail_when_the_envelope_changes_nothing(polar_runs):
    assert verdict("3.3/steer-cause") == QUALIFIED and verdict("3.8/steer-cause") == QUALIFIED
    polar_runs(run_3_3=lambda **kw: polar.run_3_3(), run_3_8=lambda **kw: polar.run_3_8())   # l ignored
    assert verdict("3.3/steer-cause") == FAILS and verdict("3.8/steer-cause") == FAILS


def test_ratio_check_fails_on_runs_that_differ(tv_runs):
    assert verdict("4.3/equivalent") == HOLDS
    tv_runs({("4.13", "heating"): ftv.run("4.2", "oscillator")})
    assert verdict("4.3/equivalent") == FAILS


def test_oscillation_check_fails_with_the_runs_swapped(tv_runs):
    assert verdict("4.6/less-oscillating") == HOLDS
    tv_runs({("4.17", "heating"): ftv.run("4.2", "heating"), ("4.2", "heating"): ftv.run("4.17", "heating")})
    assert verdict("4.6/less-oscillating") == FAILS


def test_residual_proof_gives_both_outcomes():
    """The reach bound proves a residual for (4.17) with the oscillator and none for (4.2)."""
    assert ledger._proof("4.17")["bound"] > ledger.RESIDUAL_TOL
    assert ledger._proof("4.2")["bound"] <= ledger.RESIDUAL_TOL
    assert ledger._proof_note("4.2", ledger._proof("4.2")) == ""


def test_per_reference_verdicts():
    assert [ledger._per_ref(ok, {})[1] for ok in ([True, True], [True, False], [False, False])] == \
        [HOLDS, QUALIFIED, FAILS]


def test_turtle_bound_check_fails_at_a_slow_rate(monkeypatch):
    from pputils.figures import ros
    assert verdict("5.x/bounds") == HOLDS
    monkeypatch.setattr(ledger, "_turtle", lambda law: ros.turtle_run(law, rate=5.0))
    assert verdict("5.x/bounds") == FAILS


def test_continuity_check_fails_away_from_the_jump(monkeypatch):
    assert verdict("3.1/discontinuous") == HOLDS
    monkeypatch.setattr(ledger, "SPLIT_STARTS", ((-1.0, -1.0 + 1e-3, 0.0), (-1.0, -1.0 - 1e-3, 0.0)))
    assert verdict("3.1/discontinuous") == FAILS


def test_settles_off_zero_check_fails_where_delta_converges(monkeypatch):
    assert verdict("C.2/delta-settles") == HOLDS
    monkeypatch.setattr(ledger, "run_c6", polar.run_3_2)   # law (3.3): delta goes to zero
    assert verdict("C.2/delta-settles") == FAILS


def test_unbounded_term_check_holds_for_a_term_that_grows(monkeypatch):
    assert verdict("A.5/unbounded") == FAILS
    monkeypatch.setattr(ledger, "a5_term", lambda x, M: 1.0 / x)
    assert verdict("A.5/unbounded") == HOLDS


def test_symbolic_checks_give_both_verdicts():
    """The same checker on two designs (C.8 holds, C.13 fails), on a right and a wrong transformation
    (C.1: T_b and T_a), and on a printed and a derived limit (C.3)."""
    c = ledger._appendix_c()
    assert c["C.6"]["holds"] and not c["C.12"]["holds"]
    from pputils.verification.symbolic import mu_inequality
    assert mu_inequality(0.1, "b")["holds"] and not mu_inequality(0.1, "a")["holds"]
    assert verdict("C.3/limits") == QUALIFIED


def test_proposition_and_settling_step_checks_give_both_outcomes():
    """A batch of starts: every one settles for (3.5), not for (3.16); settling steps: many with
    the heating function, none where the robot never comes near."""
    assert ledger._global("3.5")[1] == HOLDS and ledger._global("3.16")[1] == FAILS
    assert ledger.settling_steps(ftv.run("4.23", "heating")) >= 1
    assert ledger.settling_steps(ftv.run("4.23", "oscillator")) == 0
