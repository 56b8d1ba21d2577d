"""Guard the stored Monte Carlo statistics (book/data/montecarlo.json) against rot.

scripts/montecarlo.py computes 10,000 poses per bounded law once; here a smaller seeded
sample (300 per law) is recomputed with the current pputils and checked against the
claims the stored numbers make: the same (zero) violation counts, positive margins, and
goal fractions that agree within a binomial tolerance. A stored counterexample must
still violate its bound when re-simulated.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pputils import data
from pputils.verification import montecarlo as mc
from pputils.simulation import BoundViolation, simulate

DATA = data.FOLDER / "montecarlo.json"
N_CHECK = 300
SEED = 77


@pytest.fixture(scope="module")
def stored() -> dict:
    return json.loads(DATA.read_text())


def _name(key, ref):
    return key + (f"/{ref}" if ref else "")


def test_stored_sample_sizes(stored):
    for key, ref in mc.BOUNDED:
        assert stored["poses"][_name(key, ref)]["n"] >= 10_000


def test_stored_maps_cover_every_polar_law(stored):
    assert set(stored["maps"]) == set(mc.POLAR)


@pytest.mark.slow
@pytest.mark.parametrize("key,ref", mc.BOUNDED, ids=[_name(k, r) for k, r in mc.BOUNDED])
def test_recomputed_sample_agrees_with_stored(stored, key, ref):
    s = stored["poses"][_name(key, ref)]
    q0s, _ = mc.sample_poses(key, N_CHECK, SEED, ref)
    res = mc.run_batch(key, q0s, ref)
    now = mc.statistics(res, q0s)
    assert s["inconsistent"] == 0 and now["inconsistent"] == 0, "a margin <= 0 without a reported violation"
    for coord, count in s["violations"].items():
        if count == 0:
            assert now["violations"][coord] == 0, f"{coord} violated now, never in the stored sample"
    if s["n_violating"] == 0:
        for coord, w in now["worst_margin"].items():
            assert w["margin"] > 0
    for field in ("reached_fraction", "at_goal_fraction", "within_tol_fraction"):
        p = s[field]
        band = 4.0 * math.sqrt(max(p * (1 - p), 1e-3) / N_CHECK) + 0.02
        assert abs(now[field] - p) <= band, f"{field}: stored {p}, now {now[field]}"


@pytest.mark.parametrize("key,ref", mc.BOUNDED, ids=[_name(k, r) for k, r in mc.BOUNDED])
def test_stored_counterexample_still_violates(stored, key, ref):
    q0 = stored["poses"][_name(key, ref)]["counterexample"]
    if q0 is None:
        pytest.skip("no violation in the stored sample")
    with pytest.raises(BoundViolation):
        simulate(key, q0, reference=ref)


def test_batch_agrees_with_simulate():
    q0s, _ = mc.sample_poses("3.5", 6, SEED)
    b = mc.run_batch("3.5", q0s)
    s = mc.simulate_compare("3.5", q0s)
    assert np.allclose(b["time_to_goal"], s["time_to_goal"], atol=0.02, equal_nan=True)
    margin = np.vstack(list(b["min_margin"].values())).min(axis=0)
    assert np.allclose(margin, s["min_margin"], atol=5e-3)


@pytest.mark.parametrize("key", ["3.13", "3.13c", "3.16", "3.16c", "3.9", "3.5"])
def test_singular_stop_artifacts_respect_the_bound_in_simulate(stored, key):
    # runs left out of the worst margin must really respect their bounds (pputils.simulate)
    for q0 in stored["poses"][key]["singular_artifact_q0"]:
        res = simulate(key, q0)
        assert all(m["respected"] for m in res.margins().values())
