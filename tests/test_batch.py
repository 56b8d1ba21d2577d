"""The batch simulator against one-at-a-time :func:`pputils.simulate`.

For each law family, 20 random feasible poses are run both ways (6 for (2.19), whose runs cost
most: a seed whose poses reach all four sign branches of T_b, which the test checks). Metrics and tolerances:

* status (why the run stopped) is the same, except that a run may end "goal" in one and
  "singular" in the other: at the end of (3.16) r reaches 1e-12 within milliseconds of the
  at-rest condition, which may hold only for a few ms. simulate() finds these conditions by
  events, the batch checks them at its step ends (steps <= dt = 0.01 s near the goal);
* runs that end at t_final: final goal errors equal within 1e-5 (both integrators are run
  to about 1e-6 relative accuracy) and times to the goal (settling time, tol 0.01) both
  None/nan or equal within 0.02 s (two output samples); a pose whose error ends within
  2 % of the tolerance is skipped for this check, since either answer is right there;
* runs that stop early: for at least 80 % of them the batch stops within 0.05 s of
  simulate() (a short at-rest dip can be missed between step ends, and the batch then
  stops at the next one);
* bounds: the batch flags a violation exactly when simulate() raises BoundViolation; both
  margins are positive and within 1e-2 of each other (the bounds of (3.5) and (3.16)
  shrink fast near the stop, whose time differs slightly); for runs to t_final the batch's
  margin is at most simulate()'s + 1e-3 (it samples the interior stages of its steps,
  simulate() a 0.01 s grid).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pputils import BoundViolation, simulate
from pputils.verification.batch import BatchResult, branch_groups, simulate_batch
from pputils.simulation import prepare

#: 2.19 (its steps shrink as xi -> 0) and 4.23 with the heating reference cost most: slow
CASES = [("3.5", None), ("3.16c", None), ("3.9", None), pytest.param("4.23", "heating", marks=pytest.mark.slow),
         ("4.17", "oscillator"), pytest.param("2.19", None, marks=pytest.mark.slow)]
N = 20
#: (poses, seed) where not (N, 7): (2.19) costs seconds a pose both ways; these 6 reach its four branches
SAMPLE = {"2.19": (6, 9)}


def feasible_poses(law: str, reference, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        try:
            prepare(law, q, reference=reference)
        except ValueError:
            continue
        out.append(q)
    return np.array(out)


@pytest.mark.parametrize("law,reference", CASES)
def test_batch_agrees_with_simulate(law, reference):
    n, seed = SAMPLE.get(law, (N, 7))
    q0s = feasible_poses(law, reference, n, seed=seed)
    if law == "2.19":   # the poses reach the four branches of T_b (signs of e(0))
        assert len(branch_groups([prepare(law, q) for q in q0s])) == 4
    b = simulate_batch(law, q0s, reference=reference)
    assert isinstance(b, BatchResult)
    assert b.final_state.shape[0] == n and b.time_to_goal.shape == (n,)
    stop_close = []
    for i, q0 in enumerate(q0s):
        try:
            r = simulate(law, q0, reference=reference)
        except BoundViolation as exc:
            assert b.violated[exc.coordinate][i], f"pose {i}: simulate() crossed {exc.coordinate}, the batch did not"
            continue
        assert not any(v[i] for v in b.violated.values()), f"pose {i}: only the batch reports a violation"
        early = {"goal", "singular"}
        assert b.status[i] == r.status or {b.status[i], r.status} <= early, f"pose {i}: {b.status[i]} vs {r.status}"
        if r.status == "t_final":
            assert abs(b.final_error[i] - r.goal_error[-1]) <= 1e-5, f"pose {i}: final error"
            ttg = r.time_to_goal()
            if abs(r.goal_error[-1] - 0.01) > 2e-4:
                if ttg is None:
                    assert math.isnan(b.time_to_goal[i]), f"pose {i}: batch ttg {b.time_to_goal[i]} vs None"
                else:
                    assert abs(b.time_to_goal[i] - ttg) <= 0.02, f"pose {i}: ttg {b.time_to_goal[i]} vs {ttg}"
        else:
            stop_close.append(abs(b.t_stop[i] - r.t[-1]) <= 0.05)
            if b.status[i] == r.status == "goal":
                assert b.reached[i] and b.final_error[i] < 1e-3
                assert abs(b.time_to_goal[i] - r.time_to_goal()) <= 0.02 + abs(b.t_stop[i] - r.t[-1])
        for name, m in r.margins().items():
            assert b.min_margin[name][i] > 0 and m["margin"] > 0
            if r.status == "t_final":  # same horizon: the batch, sampling more finely, sees no larger margin
                assert b.min_margin[name][i] <= m["margin"] + 1e-3, f"pose {i}: margin of {name}"
            assert abs(b.min_margin[name][i] - m["margin"]) <= 1e-2, f"pose {i}: margin of {name}"
    if stop_close:
        assert np.mean(stop_close) >= 0.8, f"stop times within 0.05 s for only {np.mean(stop_close):.0%} of poses"


def test_per_pose_parameters_follow_each_pose():
    """rho0_r = 2 r0 (Fig. 3.10) is resolved per pose: a far pose must not see a near pose's bound."""
    q0s = np.array([[-0.1, -0.1, 0.0], [-3.0, -3.0, 0.0]])
    b = simulate_batch("3.16c", q0s)
    for i, q0 in enumerate(q0s):
        r = simulate("3.16c", q0)
        assert abs(b.min_margin["r"][i] - r.margins()["r"]["margin"]) <= 2e-3


@pytest.mark.slow
def test_deterministic():
    q0s = feasible_poses("3.16c", None, 10, seed=3)
    a, b = simulate_batch("3.16c", q0s), simulate_batch("3.16c", q0s)
    np.testing.assert_array_equal(a.final_state, b.final_state)
    np.testing.assert_array_equal(a.time_to_goal, b.time_to_goal)


def test_infeasible_pose_is_named_by_index():
    q0s = np.array([[-1.0, -1.0, 0.0], [-1.0, -1.0, math.pi]])  # the second faces away: gamma = pi
    with pytest.raises(ValueError, match=r"q0s\[1\]"):
        simulate_batch("3.9", q0s)


@pytest.mark.parametrize("bad", [np.zeros((3,)), np.zeros((2, 2)), np.zeros((0, 3))])
def test_bad_shape(bad):
    with pytest.raises(ValueError, match="shape"):
        simulate_batch("3.3", bad)


def test_violation_is_detected():
    """(3.13) as printed can leave its gamma bound once rho < 1: the batch must flag what simulate() raises."""
    q0s = feasible_poses("3.13", None, 30, seed=11)
    b = simulate_batch("3.13", q0s)
    for i, q0 in enumerate(q0s):
        try:
            simulate("3.13", q0)
            raised = False
        except BoundViolation:
            raised = True
        assert bool(b.violated["gamma"][i]) == raised, f"pose {i}"


def test_a_law_undefined_past_its_bound_is_a_violation_not_a_failure():
    """Saturated (3.5) cannot follow its shrinking r bound, and past it the law is NaN (a log of a
    negative number): the step size collapses against the bound. simulate() names that a crossing;
    the batch must too (it once said "failed", and the own-law check missed every crossing)."""
    from pputils import LAWS, custom_law, simulate
    from pputils.laws import law_3_5

    def saturated(t, r, gamma, delta, p):
        v, w = law_3_5(t, r, gamma, delta, p)
        return np.clip(v, -2.0, 2.0), np.clip(w, -4.0, 4.0)
    p = {"k1": 0.02, "k2": 20.0, "k3": 2.0, "rho0": 9.8, "rho_inf": 0.01, "l": 3.0, "M": 0.1}
    law = custom_law(saturated, params=p, bounds=LAWS["3.5"].bounds, t_final=8.0)
    q0s = np.array([[-1.8361, -1.6209, -1.9232], [1.7722, 1.9274, -1.0507], [-0.3, 0.2, 0.1]])
    b = simulate_batch(law, q0s)
    statuses = [simulate(law, q0, errors="return").status for q0 in q0s]
    assert statuses[:2] == ["violated", "violated"] and statuses[2] != "violated"
    assert list(b.status == "violated") == [s == "violated" for s in statuses]
    assert list(b.violated["r"]) == [True, True, False]


def test_no_margin_artifact_when_a_polar_run_passes_the_goal():
    """A trial stage across the goal (r ~ 0, gamma flipped by pi) must not count as a margin.

    This pose of (3.16) once reported a gamma margin of -2.8 without a violation.
    """
    from pputils import simulate
    q0 = [0.8153, 1.6322, 2.7153]
    b = simulate_batch("3.16", np.array([q0]))
    ref = simulate("3.16", q0).margins()
    assert b.status[0] == "singular"
    assert b.min_margin["gamma"][0] > 0 and not b.violated["gamma"][0]
    assert b.min_margin["gamma"][0] == pytest.approx(ref["gamma"]["margin"], abs=1e-2)


# ----------------------------------------------------------------------------- budget and limits (issue 16)

def test_batch_work_budget_and_stall():
    from pputils import SimulationError
    from pputils.verification.batch import MAX_STEPS
    q0s = feasible_poses("3.16", None, 4, 7)
    with pytest.raises(SimulationError, match=r"stalled.*stiff.*k2 = 1e\+200"):  # the stall check ends it
        simulate_batch("3.16", q0s, k2=1e200)
    with pytest.raises(SimulationError, match=r"max_steps = 50 "):
        simulate_batch("3.16", q0s, max_steps=50)
    b = simulate_batch("3.16", q0s)
    assert 10 * b.n_steps <= MAX_STEPS


@pytest.mark.parametrize("kwargs,match", [
    (dict(t_final=1e9), r"over the limit MAX_T_FINAL"),
    (dict(dt=1e-9), r"output samples; at most .* are allowed"),
    (dict(on_violation="warn"), r"on_violation must be"),
])
def test_batch_limits_known_up_front(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate_batch("4.23", np.array([[-1.0, -1.0, 0.0]]), **kwargs)


def test_batch_on_violation_raise():
    import dataclasses

    from pputils import LAWS
    law = dataclasses.replace(LAWS["3.3"], key="3.3-tight", bounds=lambda t, p: {"gamma": (-0.3 + 0 * t, 0.9 + 0 * t)})
    q0s = np.array([[-1.0, -1.0, 0.0], [-1.0, -0.9, 0.1]])
    b = simulate_batch(law, q0s)
    assert list(b.status) == ["violated", "violated"]
    with pytest.raises(BoundViolation) as info:
        simulate_batch(law, q0s, on_violation="raise")
    assert isinstance(info.value.result, BatchResult) and info.value.coordinate == "gamma"
