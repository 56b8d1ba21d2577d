"""The claims ledger: every verdict is pinned, and the measures are checked on synthetic signals.

A change in pputils that flips a verdict fails here with the claim's id in the test name;
if the new verdict is right, update EXPECTED and the prose of the chapter that quotes it.
"""
import math

import numpy as np
import pytest

from pputils import claims
from pputils.claims import measures as m

EXPECTED = {
    "2.2/bounded": "holds",
    "2.3/converge": "holds",
    "2.3/bounds": "holds",
    "2.21/Vdot": "qualified",
    "3.1/Vdot": "holds",
    "3.1/inputs-bounded": "holds",
    "3.1/discontinuous": "holds",
    "3.2/converge": "holds",
    "3.2/natural": "holds",
    "3.3/converge": "holds",
    "3.3/faster": "holds",
    "3.3/inputs-vanish": "holds",
    "3.3/steer-higher": "holds",
    "3.3/steer-cause": "qualified",
    "3.5/faster-equal-gains": "holds",
    "3.5/less-regular": "holds",
    "3.4/bound": "holds",
    "P3.1/global": "holds",
    "3.6/Vdot": "holds",
    "3.6/converge": "holds",
    "3.6/natural": "holds",
    "3.6/inputs-vanish": "holds",
    "3.7/bound": "holds",
    "3.10/Vdot": "holds",
    "P3.2/global": "holds",
    "3.8/gamma-faster": "qualified",
    "3.8/gamma-swing": "holds",
    "3.8/delta-slower": "holds",
    "3.8/steer-higher": "holds",
    "3.8/steer-cause": "qualified",
    "3.8/converge-printed": "fails",
    "3.8/converge-corrected": "holds",
    "3.14/Vdot": "fails",
    "3.9a/barrier": "holds",
    "3.9b/bound": "holds",
    "3.10/much-faster": "holds",
    "3.10/all-coords-faster": "holds",
    "3.10/swing-between": "holds",
    "3.10/steer-higher": "qualified",
    "3.10/steer-cause": "qualified",
    "3.11a/barrier": "holds",
    "3.11b/gamma-bound": "holds",
    "3.11c/r-bound": "holds",
    "3.17/Vdot": "qualified",
    "P3.3/global": "fails",
    "3.12/initial-greater": "holds",
    "3.12/better-distributed": "holds",
    "3.12/coords-smoother": "fails",
    "A.5/unbounded": "fails",
    "A.8/limit": "holds",
    "C.1/mu": "qualified",
    "C.3/limits": "qualified",
    "C.4/sin-ratio": "holds",
    "C.5/bracket": "holds",
    "C.8/Vdot": "holds",
    "C.13/Vdot": "fails",
    "C.2/delta-settles": "holds",
    "4.1/oscillating": "holds",
    "4.1/oscillating-cause": "holds",
    "4.8/damping": "fails",
    "4.2/shorter-transient": "holds",
    "4.2/higher-inputs": "holds",
    "4.2/settling-milder": "fails",
    "4.2/higher-gains": "holds",
    "4.2/settling-maneuvers": "holds",
    "4.3/equivalent": "holds",
    "4.4/guaranteed": "fails",
    "4.4/inputs-vanish": "qualified",
    "4.4/faster-oscillator": "holds",
    "4.7/faster-oscillator": "holds",
    "4.7/higher-inputs": "holds",
    "4.6/faster-than-first": "holds",
    "4.6/less-oscillating": "holds",
    "4.7/best": "holds",
    "4.7/pretty-fast": "fails",
    "4.7/natural": "fails",
    "4.9/converge-heating": "qualified",
    "4.10/converge-oscillator": "fails",
    "4.9/inputs-vanish": "qualified",
    "4.9/steer-higher": "fails",
    "4.9/lower-amplitude": "holds",
    "4.9/not-faster": "holds",
    "4.20/u2-bounded": "holds",
    "4.12/faster": "fails",
    "4.12/settles": "fails",
    "4.12/inputs": "qualified",
    "4.12/amplitude-higher": "fails",
    "4.12/settling-steps": "qualified",
    "4.15/e3-much-faster": "qualified",
    "4.15/barrier": "fails",
    "4.15/oscillator-better": "qualified",
    "4.16/bound": "holds",
    "4.x/bounds": "holds",
    "4.x/Vdot": "holds",
    "5.3/converge": "holds",
    "5.4/fits-matlab": "qualified",
    "5.5/converge": "holds",
    "5.6/much-faster": "qualified",
    "5.x/bounds": "holds",
    "6/best-law": "holds",
    "6/natural-path": "holds",
    "6/limits": "holds",
    "6/tv-slow": "holds",
    "6/gains-critical": "fails",
    "6/tv-oscillatory": "holds",
}


def test_every_claim_is_pinned_and_there_are_at_least_95():
    assert set(EXPECTED) == set(claims.CLAIMS)
    assert len(EXPECTED) >= 95


@pytest.fixture(scope="module")
def verdicts():
    return {v.claim.id: v for v in claims.evaluate_all()}


@pytest.mark.parametrize("claim_id", list(EXPECTED))
def test_verdict(claim_id, verdicts):
    v = verdicts[claim_id]
    assert v.verdict == EXPECTED[claim_id], (
        f"claim {claim_id} ({v.claim.subject}: \"{v.claim.quote}\") now {v.verdict}, pinned {EXPECTED[claim_id]}; "
        f"measured {v.numbers_text()}")


def test_claims_are_described(verdicts):
    for v in verdicts.values():
        c = v.claim
        assert c.quote and len(c.quote.split()) <= 18, c.id
        assert c.measure and c.criterion and c.where, c.id
        assert v.numbers, c.id
        if v.verdict == claims.QUALIFIED:
            assert v.note, f"{c.id}: a qualified verdict must say what the qualification is"


def test_table_renders_html_and_deterministic_text(verdicts):
    tab = claims.ClaimsTable(list(verdicts.values())[:5], full=True)
    html = tab._repr_html_()
    assert html.count("<tr>") == 6 and "<table" in html
    assert repr(tab) == repr(claims.ClaimsTable(list(verdicts.values())[:5], full=True))
    assert repr(tab).startswith("5 claims: ")


def test_chapter_filter():
    assert {c.chapter for c in claims.claims_of(3)} == {3}
    assert len(claims.claims_of()) == len(claims.CLAIMS)


# ----------------------------------------------------------------------------- measures on synthetic signals

T = np.linspace(0.0, 10.0, 1001)


def test_settling_time_is_the_last_crossing_and_first_arrival_the_first():
    err = np.where(T < 2, 1.0, np.where(T < 3, 0.001, np.where(T < 5, 0.5, np.exp(-(T - 5)))))
    assert m.first_arrival(T, err, 0.01) == pytest.approx(2.0, abs=0.011)
    ts = m.settling_time(T, err, 0.01)
    assert ts == pytest.approx(5 + math.log(100), abs=0.011)
    assert m.settling_time(T, np.ones_like(T), 0.01) is None
    assert m.settling_time(T, np.zeros_like(T), 0.01) == 0.0


def test_settling_time_matches_simulation_result():
    from pputils.figures import polar
    res = polar.run_3_2()
    assert m.settling_time(res.t, res.goal_error, 0.01) == res.time_to_goal(0.01)


def test_windowed_measures():
    x = np.sin(2 * np.pi * T) * np.exp(-T / 2)
    assert m.tail_max(T, x, last=2.0) == pytest.approx(np.exp(-8.25 / 2), rel=0.01)  # first crest after t = 8
    assert m.window_max(T, x, 0, 1) == pytest.approx(np.max(np.abs(x[T <= 1])))
    assert m.peak_abs(T, -3 * np.ones_like(T)) == 3.0
    assert m.tail_amplitude(T, 0.5 + np.sin(2 * np.pi * T), last=2.0) == pytest.approx(1.0, rel=1e-3)  # offset ignored
    with pytest.raises(ValueError, match="contains no sample"):
        m.window_max(T, x, 20, 30)


def test_time_inside_a_band():
    x = np.where(T < 4, 1.0, 0.0)
    assert m.time_inside(T, x, 0.5) == pytest.approx(6.0, abs=0.011)
    assert m.fraction_inside(T, x, 0.5) == pytest.approx(0.6, abs=0.002)
    assert m.time_inside(T, x, 0.5, 0, 4) == pytest.approx(0.0, abs=0.011)


def test_swing_reversals_and_increase():
    assert m.swing([1.0, 0.5, -0.3, 0.1]) == pytest.approx(0.3)
    assert m.swing([-1.0, 0.2, 0.0]) == pytest.approx(0.2)
    assert m.swing([1.0, 0.5, 0.0]) == 0.0
    assert m.reversals(np.sin(T * np.pi)) == 9
    assert m.reversals([1.0, 1e-4, -1e-4, 1.0]) == 0       # a dip below eps is not a reversal
    assert m.reversals([1.0, 0.5, -0.2, -1.0, 0.0, 0.3]) == 2 and m.reversals([]) == 0
    assert m.total_increase([3.0, 2.0, 2.5, 1.0, 1.2]) == pytest.approx(0.7)
    assert m.total_increase(np.exp(-T)) == 0.0


def test_crest_factor_path_ratio_and_vanish_time():
    assert m.crest_factor(T, np.ones_like(T)) == pytest.approx(1.0)
    burst = np.where(T < 0.5, 10.0, 0.1)
    assert m.crest_factor(T, burst) > 3
    s = np.linspace(0, 1, 101)
    assert m.path_ratio(s, s) == pytest.approx(1.0)
    assert m.path_ratio(np.cos(np.pi * s), np.sin(np.pi * s)) == pytest.approx(np.pi / 2, rel=1e-3)
    with pytest.raises(ValueError, match="ends where it starts"):
        m.path_ratio([0.0, 1.0, 0.0], [0.0, 0.0, 0.0])
    v, w = np.exp(-T), 2 * np.exp(-T)
    assert m.vanish_time(T, v, w, 0.05) == pytest.approx(math.log(40), abs=0.011)


def test_bad_input():
    with pytest.raises(ValueError, match="same non-zero length"):
        m.settling_time([0.0, 1.0], [1.0], 0.1)


# ----------------------------------------------------------------------------- settings searches (precomputed)

from pputils.claims import search  # noqa: E402

STORED = search.load(search.DATA)


def test_stored_search_covers_the_stated_grids():
    for key, s in search.SEARCHES.items():
        stored = [{k: r[k] for k in s.grid} for r in STORED[key]]
        assert stored == s.points(), f"book/data/settings_search.json is stale for {key}: rerun python -m pputils.claims.search"


def _sample():
    out = []
    for key in search.SEARCHES:
        rows = STORED[key]
        ok = [i for i, r in enumerate(rows) if r["ok"]]
        out += [(key, 0)] + ([(key, ok[0])] if ok else [])
    return out


@pytest.mark.parametrize("key, index", _sample())
def test_stored_search_point_recomputes(key, index):
    s = search.SEARCHES[key]
    stored = STORED[key][index]
    fresh = search.run_point(s, {k: stored[k] for k in s.grid})
    assert fresh["ok"] == stored["ok"] and fresh["broken"] == stored["broken"]
    for name in ("time_to_goal", "tail", "peak_v", "peak_omega"):
        if stored[name] is None:
            assert fresh[name] is None
        else:
            assert fresh[name] == pytest.approx(stored[name], rel=1e-6, abs=1e-9)


def test_search_table_gives_the_inputs_a_setting_needs():
    """Fig 5.6's best setting is shown with its peak inputs beside those of the figure's own settings."""
    row = search.summary_rows(keys=["5.6"])[0]
    best = search._best(STORED["5.6"])
    assert f"best: |v| {best['peak_v']:.3g} m/s" in row["peak inputs"] and "the figure's settings: |v| " in row["peak inputs"]


# ----------------------------------------------------------------------------- prose numbers and tables

def test_fmt_formats_what_the_prose_glues():
    assert claims.fmt(6.8203) == "6.82"
    assert claims.fmt(np.float64(0.0036789), ".2g") == "0.0037"
    assert claims.fmt(None) == "none"
    assert claims.fmt(19, "d") == "19" and claims.fmt(np.int64(4), "d") == "4"
    assert claims.fmt("4 of 6") == "4 of 6"
    assert claims.glue(x=1.0) is None        # a cell ending with glue shows nothing


def test_table_is_text_and_html():
    from pputils.figures import plotting
    t = plotting.table([{"a": "1", "b": "x<y"}], ["a", "b"])
    assert isinstance(t, str) and t.splitlines()[0].startswith("a")
    assert repr(t) == str(t)
    html = t._repr_html_()
    assert "<th>a</th>" in html and "<td>x&lt;y</td>" in html


def test_round_off_is_printed_the_same_on_every_machine():
    """Numbers below ROUND_OFF (whose digits depend on the CPU) print as bounds, not as digits."""
    from pputils.claims.ledger import ROUND_OFF, _fmt
    from pputils.verification.symbolic import _num
    assert ROUND_OFF == 1e-12
    for v in (0.0, 2.2e-16, 4.45e-15, 9.9e-13):
        assert _fmt(v) == "< 1e-12" and _num(v, ".2g") == "< 1e-12"
    assert _fmt(-3e-16) == "> -1e-12" and _num(-3e-16, ".3g") == "> -1e-12"
    assert _fmt(2e-12) == "2e-12" and _num(-0.0237, ".3g") == "-0.0237"


def test_glue_keeps_each_text_for_jupyterlab():
    claims.glue(demo_value=(1.23456, ".2f"), demo_text="three")
    assert claims.glued.demo_value == "1.23" and repr(claims.glued.demo_value) == "1.23"   # shown bare by {eval}
    assert repr(claims.glued.demo_text) == "three"


def test_every_number_of_the_prose_is_glued_in_its_notebook():
    """``{eval}`claims.glued.NAME` `` in a notebook's markdown: NAME is glued by that notebook
    (its saved outputs, which nbval checks and the book build pastes)."""
    import json
    import re
    from pathlib import Path

    from pputils.claims import inline

    book = Path(__file__).resolve().parents[1] / "book"
    missing, seen = [], 0
    for path in sorted(book.glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        glued = {o["metadata"]["scrapbook"]["name"] for c in cells if c["cell_type"] == "code"
                 for o in c.get("outputs", []) if "scrapbook" in o.get("metadata", {})}
        for c in cells:
            if c["cell_type"] == "markdown":
                for expr in re.findall(r"\{eval\}`([^`]*)`", "".join(c["source"])):
                    seen += 1
                    m = inline.EXPRESSION.fullmatch(expr)
                    if m is None or m.group(1) not in glued:
                        missing.append(f"{path.name}: {expr}")
    assert seen > 200 and not missing, (seen, missing)


def test_glue_saved_quotes_another_notebooks_saved_number():
    """Chapter 6 quotes chapter 5's numbers: glued again from its saved outputs; a name it never glued is refused."""
    import json
    from pathlib import Path

    from pputils.claims import glued, inline
    saved = inline.glued_texts(json.loads((Path(__file__).resolve().parents[1] / "book" / "ch5_ros.ipynb").read_text()))
    claims.glue_saved("ch5_ros", "hold_3_5")
    assert glued.hold_3_5 == saved["hold_3_5"] and glued.hold_3_5[0].isdigit()
    with pytest.raises(KeyError, match="ch5_ros.ipynb glues no text named not_glued"):
        claims.glue_saved("ch5_ros", "hold_3_13", "not_glued")
