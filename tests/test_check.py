"""pputils.verification.check: the reviewer's verdicts on a law of your own (issue 26).

Each kind of mistake a student makes is caught, with a counterexample; a law that is fine passes;
the thesis' laws give the verification appendix's verdicts; the command line prints the same report.
Sample sizes are small (a few starts): the defaults are measured in bench/run.py.
"""
from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pputils
from pputils.verification import symbolic
from pputils.verification.check import check

PARAMS = {"k1": 1.0, "k2": 3.0, "k3": 2.0}


def aicardi(t, r, gamma, delta, p):  # (3.3), numpy
    return (p["k1"] * r * np.cos(gamma),
            p["k2"] * gamma + p["k1"] * np.sin(gamma) * np.cos(gamma) / gamma * (gamma + p["k3"] * delta))


def V33(t, r, gamma, delta, p):
    return (r**2 + gamma**2 + p["k3"] * delta**2) / 2


def claim33(t, r, gamma, delta, p):
    return -p["k1"] * r**2 * np.cos(gamma) ** 2 - p["k2"] * gamma**2


def V33_branchy(t, r, gamma, delta, p):  # an if on a coordinate: sympy cannot trace it
    half = (r * r + gamma * gamma) / 2
    return half + p["k3"] * delta * delta / 2 if delta > 0 else half + p["k3"] * (-delta) ** 2 / 2


def test_a_law_that_is_fine_passes_in_one_line():
    law = pputils.custom_law(aicardi, params=PARAMS, lyapunov=V33, vdot_claim=claim33)
    rep = check(law, n_states=300, n_starts=8)
    assert rep.passed and rep.lyapunov["method"] == "symbolic" and rep.lyapunov["reduced_by_sympy"]
    assert rep.convergence["settled"] == 8 and rep.bounds is None
    assert "\n" not in str(rep) and str(rep).startswith("law custom passes")


def test_a_wrong_sign_in_the_claim_is_caught_symbolically_and_numerically():
    def wrong(t, r, gamma, delta, p):  # the k2 term with the wrong sign
        return -p["k1"] * r**2 * np.cos(gamma) ** 2 + p["k2"] * gamma**2
    for V, method in ((V33, "symbolic"), (V33_branchy, "numerical")):
        law = pputils.custom_law(aicardi, params=PARAMS, lyapunov=V, vdot_claim=wrong)
        rep = check(law, n_states=300, n_starts=2)
        lyap = rep.lyapunov
        assert not rep.passed and lyap["method"] == method and lyap["violated"] == "V' != claim"
        ce = lyap["counterexample"]  # at that state V' - claim = -2 k2 gamma^2
        assert lyap["largest_violation"] == pytest.approx(-2 * 3.0 * ce["gamma"] ** 2, rel=1e-3)
        x, y, th = ce["q0"]  # the pose of that state has these polar coordinates (3.1)
        assert math.hypot(x, y) == pytest.approx(ce["r"], rel=1e-5)
        assert "FAILS" in str(rep) and "q0" in str(rep)


def test_a_wrong_sign_in_the_law_makes_vdot_positive():
    def flipped(t, r, gamma, delta, p):
        v, w = aicardi(t, r, gamma, delta, p)
        return v, -w
    law = pputils.custom_law(flipped, params=PARAMS, lyapunov=V33)
    rep = check(law, n_states=300, n_starts=1, work=20_000)  # a stiff closed loop: a small budget
    lyap = rep.lyapunov
    assert not lyap["holds"] and lyap["violated"] == "V' > 0" and lyap["largest_violation"] > 0
    assert rep.convergence["settled"] == 0 and "work budget" in rep.convergence["budget_spent"]


def test_a_law_that_crosses_its_bound_from_some_starts():
    law = pputils.custom_law(aicardi, params=PARAMS, bounds=lambda t, p: {"delta": (-2.5, 2.5)})
    rep = check(law, n_starts=40)
    b = rep.bounds
    assert not rep.passed and 0 < b["crossed"] < 40 and not b["held"]
    q0 = b["counterexamples"][0]["q0"]
    with pytest.raises(pputils.BoundViolation):  # the reported start does cross when simulated
        pputils.simulate(law, q0)


def test_a_law_that_does_not_converge():
    law = pputils.custom_law(lambda t, r, g, d, p: (r * np.cos(g), 3 * g))  # (3.3) without its cancelling term
    rep = check(law, n_starts=10)
    c = rep.convergence
    assert not rep.passed and c["settled"] < 10 and c["not_settled"]
    start = c["not_settled"][0]
    assert pputils.simulate(law, start["q0"]).time_to_goal() is None


def test_bad_arguments_name_the_condition():
    with pytest.raises(ValueError, match="n_starts"):
        check("3.3", n_starts=0)
    with pytest.raises(ValueError, match="unknown law key"):
        check("9.9")


@pytest.mark.parametrize("key", ["3.13", "3.16c", pytest.param("3.16", marks=pytest.mark.slow)])
def test_thesis_laws_give_the_appendix_verdicts(key):
    rep = check(key, n_starts=6)
    appendix = symbolic.lyapunov_check(key)
    assert rep.lyapunov["holds"] == appendix.holds == pputils.LAWS[key].claim_holds
    if not appendix.holds:  # the printed (3.13), (3.16): the residual the errata name
        assert rep.lyapunov["errata_residual"] and rep.lyapunov["residual"] == str(appendix.residual)
        assert "V' - claim" in str(rep)
    assert rep.bounds["held"]


def test_cli_checks_a_law_in_a_file(tmp_path):
    (tmp_path / "mine.py").write_text(
        "import numpy as np\nimport pputils\n"
        "law = pputils.custom_law(lambda t, r, g, d, p: (r * np.cos(g), 3 * g),\n"
        "                         lyapunov=lambda t, r, g, d, p: (r**2 + g**2) / 2,\n"
        "                         vdot_claim=lambda t, r, g, d, p: -r**2 * np.cos(g)**2 + 3 * g**2)\n")
    run = subprocess.run([sys.executable, "-m", "pputils", "check", "mine.py:law", "--states", "200", "--starts", "3"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert run.returncode == 1, run.stderr
    out = json.loads(run.stdout)
    assert out["law"] == "custom" and not out["passed"] and out["lyapunov"]["violated"] == "V' != claim"
    bad = subprocess.run([sys.executable, "-m", "pputils", "check", "mine.py:nothing"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=900)
    assert bad.returncode == 2 and "no law named 'nothing'" in bad.stderr and not bad.stdout


def test_the_numerical_path_tells_the_printed_316_from_the_corrected():
    from pputils import laws  # wrapped as in bench/check.py: numpy inside pputils.laws, so not traced
    L = pputils.LAWS["3.16c"]
    params = {k: v for k, v in L.defaults["none"].items() if not callable(v)} | {"rho0_r": 3.0}
    good, bad = (check(pputils.custom_law(fn, params=params, lyapunov=laws.V_3_16, vdot_claim=laws.Vdot_3_16,
                                          bounds=L.bounds, t_final=6.0), n_states=500, n_starts=1).lyapunov
                 for fn in (laws.law_3_16c, laws.law_3_16))
    assert good["method"] == bad["method"] == "numerical"
    assert good["holds"] and not bad["holds"] and bad["violated"] == "V' != claim"


BOOK = Path(__file__).resolve().parents[1] / "book"

#: every notebook with an own-law exercise (label ``ex-...-own...``, or the page "Your own law"): does
#: its solution's law pass? (Chapter 4's holds its Lyapunov claim but settles too slowly, as the page says.)
OWN_LAW = {"own_law": True, "ch2_preliminaries": True, "ch3_polar": True, "ch4_time_varying": False, "ch5_ros": True}


def test_every_own_law_exercise_is_listed():
    found = {p.stem for p in BOOK.glob("*.ipynb") if re.search(r":label: ex-[\w-]*-own", p.read_text())}
    assert found | {"own_law"} == set(OWN_LAW)


@pytest.mark.parametrize("name", sorted(OWN_LAW))
def test_the_own_law_exercises_end_with_the_check(name):
    """The saved outputs (nbval keeps them current) show the solution's verdict and a law that
    fails with a counterexample (a state or a start)."""
    cells = json.loads((BOOK / f"{name}.ipynb").read_text())["cells"]
    start = next(i for i, c in enumerate(cells) if re.search(r"own-law|:label: ex-[\w-]*-own|## Check your law",
                                                             "".join(c["source"])))
    printed = ["".join(o.get("text", "")) for c in cells[start:] if c["cell_type"] == "code"
               and "check(" in "".join(c["source"]) for o in c["outputs"]]
    verdicts = [p.splitlines()[0] for p in printed if p.startswith("law ")]
    assert any(" passes: " in v for v in verdicts) is OWN_LAW[name], verdicts
    failing = [p for p in printed if p.startswith("law ") and p.splitlines()[0].endswith("FAILS:")]
    assert any(re.search(r"at \{'t'|start \[", p) for p in failing), verdicts


def test_a_time_varying_law_is_traced_through_its_error_dynamics():
    def my_tv(t, e1, e2, e3, vd, p):  # the exercise of chapter 4
        return -p["k1"] * e1, -p["k2"] * vd * e2 - p["k3"] * np.sin(e3)

    def V(t, e1, e2, e3, p):  # the vd e2 sin(e3) terms cancel: V' = -k1 k2 e1^2 - k3 sin^2 e3
        return p["k2"] / 2 * (e1**2 + e2**2) + 1 - np.cos(e3)
    params = {"k1": 0.5, "k2": 2.0, "k3": 1.5}
    for sign, holds in ((-1, True), (1, False)):
        law = pputils.custom_law(my_tv, family="tv", params=params, lyapunov=V, t_final=5.0,
                                 vdot_claim=lambda t, e1, e2, e3, vd, p, s=sign: -p["k1"] * p["k2"] * e1**2
                                 + s * p["k3"] * np.sin(e3) ** 2)
        lyap = check(law, n_states=300, n_starts=1).lyapunov
        assert lyap["method"] == "symbolic" and lyap["holds"] is holds and lyap["reduced_by_sympy"] is holds


def test_import_pputils_does_not_load_the_check():
    code = "import sys, pputils; print(sorted(m for m in sys.modules if m.startswith(('pputils.verification', 'sympy')))[:3])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
