"""Property-based tests (hypothesis): for random feasible initial poses and random gains,
every law whose Lyapunov claim holds keeps its bounds and its V never increases.

Runs :func:`pputils.simulate` (the production integrator). ``derandomize=True`` makes
the examples the same on every run, so CI is deterministic.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from pputils import simulate
from pputils.verification.montecarlo import GAIN_RANGES
from pputils.simulation import prepare

#: laws whose claim holds (and 2.19, whose true V' is <= 0), with their reference generator
CASES = [("2.19", None), ("3.5", None), ("3.9", None), ("3.13c", None), ("3.16c", None),
         ("4.17", "heating"), ("4.17", "oscillator"), ("4.20", "heating"), ("4.20", "oscillator"),
         ("4.23", "heating"), ("4.23", "oscillator")]
#: simulated horizon (s): long enough for the bounds to shrink, short enough for CI
T_FINAL = {"2.19": 4.0, "3.5": 6.0, "3.9": 8.0, "3.13c": 10.0, "3.16c": 3.0}
T_FINAL_TV = 20.0

#: 2.19 costs most (its steps shrink as xi -> 0): slow
PARAMS = [pytest.param(k, r, id=f"{k}-{r}" if r else k, marks=[pytest.mark.slow] if k == "2.19" else [])
          for k, r in CASES]

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])

poses = st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-math.pi, math.pi))


def _gains(key: str, ref: str | None):
    fields = {name: st.floats(lo, hi) for name, (lo, hi, _) in GAIN_RANGES[(key, ref)].items()}
    return st.fixed_dictionaries(fields)


def _params(p: dict) -> dict:
    p = dict(p)
    if "kd_frac" in p:
        p["kd"] = p.pop("kd_frac") * 2.0 * math.sqrt(p["kn2"])
    return p


def _feasible(key, q0, ref, p) -> bool:
    if math.hypot(q0[0], q0[1]) < 0.05:
        return False
    try:
        s = prepare(key, q0, reference=ref, **p)
    except ValueError:
        return False
    return s.law.family != "dfl" or abs(s.p["xi0"]) >= 0.05 * math.hypot(q0[0], q0[1])


def _check(key, ref, q0, p):
    assume(_feasible(key, q0, ref, p))
    res = simulate(key, q0, t_final=T_FINAL.get(key, T_FINAL_TV), reference=ref, **p)  # BoundViolation fails
    for name, m in res.margins().items():
        assert m["respected"], f"{name} left its bound at t = {m['t']}"
    V = res.V
    assert np.all(np.isfinite(V))
    rise = np.diff(V)
    tol = 1e-6 * (1.0 + np.abs(V[:-1]))
    assert np.all(rise <= tol), f"V rose by {rise.max():.3g} at t = {res.t[int(np.argmax(rise))]:.3f}"


@pytest.mark.parametrize("key,ref", PARAMS)
def test_bounds_hold_and_V_decreases_default_gains(key, ref):
    @SETTINGS
    @given(q0=poses)
    def inner(q0):
        _check(key, ref, q0, {})
    inner()


@pytest.mark.parametrize("key,ref", PARAMS)
def test_bounds_hold_and_V_decreases_random_gains(key, ref):
    @settings(SETTINGS, max_examples=15)
    @given(q0=poses, p=_gains(key, ref))
    def inner(q0, p):
        _check(key, ref, q0, _params(p))
    inner()
