"""The input contract of the public API and the command line (issue 16), as hypothesis properties.

Every input either runs to a finite result or fails with one of the documented errors
(``ValueError`` for a bad value, naming it; ``SimulationError`` / ``BoundViolation`` for
a run that cannot continue), within a time limit; the command line exits 0, 1 or 2 with
one line on stderr and never a traceback, and prints strict JSON on success.

Seeded: ``derandomize=True`` and no example database, so every run draws the same
examples. Simulations are short (small ``t_final``) to keep the module under a minute.

The work budgets (``simulate``: ``max_evals``; ``simulate_batch``: ``max_work`` in
pose-steps; the robot model: ``max_work`` checked up front; the turtlesim replicas: their
event-loop limits) are tested at their defaults on the worst inputs found, and as a
property with small budgets: the run time is bounded by the budget, whatever the batch size.
"""
from __future__ import annotations

import contextlib
import collections
import io
import json
import math
import signal
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from scipy.integrate import RK45

import pputils
from pputils import LAWS, BoundViolation, SimulationError, simulate
from pputils.ros import turtlesim as ts
from pputils.verification.batch import simulate_batch
from pputils.cli import main
from pputils import custom_law

Q0 = (-1.0, -1.0, 0.0)
#: CPU-time limit of one run inside these tests, a guard against hangs (the issue's limit is 30 s)
LIMIT_S = 30.0

SETTINGS = settings(derandomize=True, database=None, deadline=None, max_examples=40,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

#: values that are not finite real numbers: each must be refused with a ValueError naming the argument
NOT_NUMBERS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, None, True, False, "1", "pi", b"1", [1.0], (1.0,), {}, 1j,
                     np.complex128(1.0), np.complex64(2.0), np.bool_(True), np.float64("nan"), np.float32("inf"),
                     10**400, -(10**400), object()]),
    st.complex_numbers(allow_nan=False, allow_infinity=False),
    st.text(max_size=4),
)
LAW_KEYS = sorted(LAWS)
#: share of the wide draws (far poses, extreme gains) that must reach the simulator (not be refused up front)
WIDE_REACHED = 0.3


def names(*parts: str) -> str:
    """A ``match=`` pattern: the message holds each part (the argument, the condition), in any
    order and any wording around them."""
    return "(?s)" + "".join(f"(?=.*{p})" for p in parts)


class Overtime(BaseException):
    """Not an Exception, so that no ``except Exception`` in the code under test can swallow it."""


@contextlib.contextmanager
def time_limit(seconds: float = LIMIT_S):
    """Fail (not hang) when the block spends more than ``seconds`` of this process's CPU time
    (a loaded machine does not trip it: wall time is not what a budget bounds)."""
    def _raise(*_):
        raise Overtime(f"ran longer than {seconds:g} s of CPU time")
    old = signal.signal(signal.SIGPROF, _raise)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, old)


def _finite_result(res) -> None:
    """A returned result is finite everywhere it reports a number."""
    assert res.status in ("goal", "t_final", "singular", "violated"), res.status
    assert res.t.size >= 1 and np.all(np.diff(res.t) > 0)
    for name in ("t", "x", "y", "theta", "v", "omega"):
        assert np.all(np.isfinite(getattr(res, name))), f"{name} is not finite ({res.status}: {res.message})"
    for name, values in res.coords.items():
        assert np.all(np.isfinite(values)), f"coordinate {name} is not finite ({res.status})"
    json.dumps(_jsonable(res.summary()), allow_nan=False)


def _jsonable(obj):
    from pputils.cli import strict_json
    notes: list[str] = []
    out = strict_json(obj, notes)
    assert not notes, notes
    return out


def outcome(fn):
    """Run ``fn`` under the time limit; return its value or the documented error class name. Anything else fails."""
    try:
        with time_limit():
            value = fn()
    except BoundViolation as exc:
        assert str(exc) and math.isfinite(exc.t)
        return "BoundViolation"
    except SimulationError as exc:
        assert str(exc) and math.isfinite(exc.t)
        return "SimulationError"
    except ValueError as exc:
        assert str(exc)
        return "ValueError"
    return value


#: outcomes of a run that reached the simulator (not refused up front)
REACHED = ("result", "SimulationError", "BoundViolation")


class Tally:
    """Outcomes of a property's examples: a property whose examples are (nearly) all refused up
    front tests nothing past the argument checks, so each property states what share must reach the code."""

    def __init__(self):
        self.counts = collections.Counter()

    def __call__(self, label: str) -> None:
        event(label)
        self.counts[label] += 1

    def assert_share(self, labels, share: float) -> None:
        n = sum(self.counts.values())
        k = sum(self.counts[label] for label in labels)
        assert n and k >= share * n, f"only {k} of {n} examples ended in {labels}: {dict(self.counts)}"


# ----------------------------------------------------------------------------- bad values: one ValueError each

SIM_NUMBERS = ("q0[0]", "q0[1]", "q0[2]", "goal[0]", "goal[1]", "goal[2]", "t_final", "dt", "rtol", "atol", "stop_tol")


@SETTINGS
@given(law=st.sampled_from(LAW_KEYS), where=st.sampled_from(SIM_NUMBERS + ("param",)), bad=NOT_NUMBERS,
       pick=st.integers(0, 50))
def test_simulate_refuses_every_non_number_naming_it(law, where, bad, pick):
    entry = LAWS[law]
    reference = entry.references[0] if entry.references[0] != "none" else None
    kwargs = {"t_final": 0.05}
    q0, goal = list(Q0), [0.0, 0.0, 0.0]
    if where.startswith(("q0", "goal")):
        (q0 if where.startswith("q0") else goal)[int(where[-2])] = bad
        name = where[:-3]
    elif where == "param":
        name = sorted(entry.defaults[reference or "none"])[pick % len(entry.defaults[reference or "none"])]
        kwargs[name] = bad
    else:
        if bad is None and where in ("t_final", "rtol", "atol"):  # None means "the default" there
            return
        name = where
        kwargs[where] = bad
    with time_limit(), pytest.raises(ValueError) as info:
        simulate(law, tuple(q0), goal=tuple(goal), reference=reference, **kwargs)
    assert name in str(info.value)


@SETTINGS
@given(key=st.one_of(st.sampled_from([4.2, 4.20, 3.3, 3.16, 2, 2.17, None, True, b"3.3"]), st.floats(), st.integers()))
def test_a_law_key_must_be_a_string(key):
    with pytest.raises(ValueError, match="law key must be a string"):
        simulate(key, Q0, t_final=0.05)


@SETTINGS
@given(where=st.sampled_from(["q0s", "t_final", "dt", "stop_tol", "tol", "rtol", "atol", "k1", "goal"]),
       bad=NOT_NUMBERS)
def test_batch_refuses_every_non_number_naming_it(where, bad):
    q0s = [list(Q0), [-1.0, 0.5, 0.3]]
    kwargs = {"t_final": 0.05}
    if where == "q0s":
        q0s[1][2] = bad
    elif where == "goal":
        kwargs["goal"] = (0.0, bad, 0.0)
    else:
        if bad is None and where == "t_final":
            return
        kwargs[where] = bad
    with time_limit(), pytest.raises(ValueError) as info:
        simulate_batch("3.3", q0s, **kwargs)
    assert where in str(info.value)


@SETTINGS
@given(where=st.sampled_from(["rate", "t_final", "dt", "goal_tol", "r_stop", "start", "goal", "k1"]), bad=NOT_NUMBERS)
def test_turtlesim_refuses_every_non_number_naming_it(where, bad):
    kwargs = {"t_final": 0.2}
    if where in ("start", "goal"):
        kwargs[where] = (bad, 5.0, 0.0)
    else:
        kwargs[where] = bad
    with time_limit(), pytest.raises(ValueError) as info:
        ts.run("3.3", **kwargs)
    assert where in str(info.value)


@SETTINGS
@given(where=st.sampled_from(["param", "t_final"]), bad=NOT_NUMBERS)
def test_custom_law_refuses_every_non_number(where, bad):
    def law(t, r, gamma, delta, p):
        return p["k"] * r * np.cos(gamma), 3.0 * gamma
    with pytest.raises(ValueError) as info:
        if where == "param":
            custom_law(law, params={"k": bad})
        else:
            custom_law(law, params={"k": 1.0}, t_final=bad)
    assert ("k" if where == "param" else "t_final") in str(info.value)


def test_output_grids_too_large_are_refused_up_front():
    """A dt so small that the output cannot fit is a ValueError stating the limit (was MemoryError)."""
    with pytest.raises(ValueError, match=names("dt", r"at most 1e\+06", "memory")):
        simulate("3.3", Q0, t_final=1.0, dt=1e-12)
    with pytest.raises(ValueError, match=r"at most 1e\+05 are allowed \(run time\)"):
        simulate_batch("3.3", [Q0], t_final=1.0, dt=1e-9)
    with pytest.raises(ValueError, match="rounds to 0"):  # ZeroDivisionError before
        ts.run("3.3", t_final=0.1, dt=1e-7)
    with pytest.raises(ValueError, match="rounds to 0"):  # infinite event loop before
        ts.run("3.3", t_final=0.1, rate=1e7)
    with pytest.raises(ValueError, match="controller ticks"):
        ts.run("3.3", t_final=300.0, rate=1e3)
    with pytest.raises(ValueError, match="below 1e-09 s"):  # LSODA looped for ever on 1e-320
        simulate(custom_law(lambda t, r, g, d, p: (r, g), t_final=1e-320), Q0)


# ----------------------------------------------------------------------------- any numbers: finite or documented

def sometimes(rare, usual, every: int):
    """``rare`` once in ``every`` draws, else ``usual``: the narrow draws keep their refused values
    (zero or negative gains, a start at the goal) but mostly reach the simulator."""
    return st.tuples(st.integers(1, every), rare, usual).map(lambda d: d[1] if d[0] == 1 else d[2])


def _law_params(draw, law: str, reference: str | None, wide: bool) -> dict:
    defaults = LAWS[law].defaults[reference or "none"]
    names = draw(st.lists(st.sampled_from(sorted(defaults)), max_size=3, unique=True))
    out = {}
    factors = sometimes(st.sampled_from([0.0, -1.0, -1e300]),
                        st.one_of(st.floats(1e-6, 1e3), st.sampled_from([1e6, 1e100])) if wide else st.floats(0.5, 2.0),
                        10)
    for name in names:
        base = defaults[name]
        base = 1.0 if callable(base) else float(base)
        factor = draw(factors)
        out[name] = base * factor if base else factor
    return out


@st.composite
def simulations(draw, wide: bool = False):
    """A law, pose, goal, reference, horizon and parameters. ``wide``: far poses, extreme gains.

    The narrow draw (gains within a factor 2 of the thesis', poses within 3 m) mostly runs to
    its end; the wide draw ends in a result, the simulator's work budget or a refused value.
    """
    law = draw(st.sampled_from(LAW_KEYS))
    refs = LAWS[law].references
    reference = None if refs == ("none",) else draw(st.sampled_from(refs))
    span = 350.0 if wide else 3.0  # wide: start and goal within MAX_DISTANCE (1000 m) of each other
    odd = st.sampled_from([0.0, 1e-9, -1e-9, math.pi, -math.pi])
    pose = st.one_of(st.floats(-span, span), odd) if wide else sometimes(odd, st.floats(-span, span), 4)
    q0 = (draw(pose), draw(pose), draw(st.floats(-4.0, 4.0)))
    goal = draw(st.one_of(st.just((0.0, 0.0, 0.0)), st.tuples(pose, pose, st.floats(-4.0, 4.0))))
    kwargs = {"t_final": draw(st.floats(0.01, 2.0 if wide else 1.0)), "dt": draw(st.sampled_from([0.01, 0.05, 1e-3]))}
    return law, q0, goal, reference, kwargs, _law_params(draw, law, reference, wide)


def _check_simulation(case, **budget) -> str:
    law, q0, goal, reference, kwargs, params = case
    out = outcome(lambda: simulate(law, q0, goal=goal, reference=reference, **kwargs, **budget, **params))
    if isinstance(out, str):
        return out
    _finite_result(out)
    return "result"


def _check_batch(case, n: int, **budget) -> str:
    law, q0, goal, reference, kwargs, params = case
    q0s = [(q0[0] + 0.1 * i, q0[1], q0[2]) for i in range(n)]
    out = outcome(lambda: simulate_batch(law, q0s, goal=goal, reference=reference, **kwargs, **budget, **params))
    if isinstance(out, str):
        return out
    assert out.status.shape == (n,) and set(out.status) <= {"t_final", "goal", "singular", "violated", "failed"}
    assert np.all(np.isfinite(out.t_stop)) and np.all((0 <= out.t_stop) & (out.t_stop <= out.t_end + 1e-9))
    live = out.status != "failed"
    assert np.all(np.isfinite(out.final_state[live]))
    return "result"


def test_simulate_gives_a_finite_result_or_a_documented_error():
    tally = Tally()

    @SETTINGS
    @given(case=simulations())
    def prop(case):
        tally(_check_simulation(case))
    prop()
    tally.assert_share(("result",), 0.6)


def test_simulate_far_poses_and_extreme_gains_end_finite_or_documented():
    tally = Tally()

    @settings(SETTINGS, max_examples=30)
    @given(case=simulations(wide=True))
    def prop(case):  # a tenth of the default work budget: the runs that spend it stay short
        tally(_check_simulation(case, max_evals=30_000))
    prop()
    tally.assert_share(REACHED, WIDE_REACHED)


def test_simulate_is_deterministic():
    tally = Tally()

    @settings(SETTINGS, max_examples=15)
    @given(case=simulations())
    def prop(case):
        law, q0, goal, reference, kwargs, params = case
        a = outcome(lambda: simulate(law, q0, goal=goal, reference=reference, **kwargs, **params))
        b = outcome(lambda: simulate(law, q0, goal=goal, reference=reference, **kwargs, **params))
        if isinstance(a, str):
            assert a == b
            tally(a)
        else:
            assert np.array_equal(a.x, b.x) and np.array_equal(a.theta, b.theta) and a.status == b.status
            tally("result")
    prop()
    tally.assert_share(("result",), 0.6)


def test_batch_gives_finite_summaries_or_a_documented_error():
    tally = Tally()

    @settings(SETTINGS, max_examples=20)
    @given(case=simulations(), n=st.integers(1, 4))
    def prop(case, n):
        tally(_check_batch(case, n))
    prop()
    tally.assert_share(("result",), 0.3)  # a batch is refused when any of its poses is


def test_batch_far_poses_and_extreme_gains_end_finite_or_documented():
    tally = Tally()

    @settings(SETTINGS, max_examples=15)
    @given(case=simulations(wide=True), n=st.integers(1, 4))
    def prop(case, n):  # a tenth of the default work budget
        tally(_check_batch(case, n, max_work=500_000))
    prop()
    tally.assert_share(REACHED, WIDE_REACHED)


@settings(SETTINGS, max_examples=20)
@given(law=st.sampled_from(["3.3", "3.5", "3.9", "3.13c", "3.16c"]),
       rate=st.one_of(st.floats(0.5, 500.0), st.floats(0.5, 500.0), st.sampled_from([0.0, -1.0, 1e7, 2e6, 1e-13])),
       dt=st.one_of(st.just(ts.DT), st.just(ts.DT), st.floats(1e-3, 0.1), st.sampled_from([0.0, 1e-7, 5e-7, 1e3])),
       t_final=st.one_of(st.floats(0.01, 2.0), st.floats(0.01, 2.0), st.floats(0.01, 2.0),
                         st.sampled_from([0.0, 1e300, 1e-9]), st.floats(1e4, 1e6)),
       x0=st.floats(0.0, ts.WINDOW))
def test_turtlesim_gives_a_finite_log_or_a_documented_error(law, rate, dt, t_final, x0):
    out = outcome(lambda: ts.run(law, rate=rate, dt=dt, t_final=t_final, start=(x0, 1.0, 0.0)))
    event(out if isinstance(out, str) else "log")
    if isinstance(out, str):
        return
    for name in ("t", "x", "y", "theta", "v", "omega"):
        assert np.all(np.isfinite(getattr(out, name)))


# ----------------------------------------------------------------------------- runs that end in a budget

class _Collapsing(RK45):
    """RK45 whose step fails from t = 0.2 s on, as scipy's solvers fail when the step size falls below
    the spacing of the floating-point numbers."""

    def _step_impl(self):
        if self.t > 0.2:
            return False, "Required step size is less than spacing between numbers."
        return super()._step_impl()


@pytest.mark.parametrize("law,q0,kwargs,ends_in", [
    # the longest horizon accepted (MAX_T_FINAL), on a budget it outlasts: the work budget ends it
    ("4.23", Q0, {"t_final": 3600.0, "dt": 0.1, "max_evals": 20_000}, "work budget of max_evals = 20000"),
    # a start 990 m away (within MAX_DISTANCE) at the default horizon: the work budget again
    ("4.2", (700.0, 700.0, 0.0), {"max_evals": 5_000}, "work budget of max_evals = 5000"),
    # stiff gain at the default budget: the pace check gives up early
    ("3.16", Q0, {"k2": 1e200}, "the run stalled"),
    # a solver whose step size collapses at t = 0.2 s: the collapse check (a natural case, k2 = 1e100,
    # collapses on one CPU and stalls on another, where LSODA accepts a non-finite step first)
    ("3.16", Q0, {"method": _Collapsing, "t_final": 2.0}, "the step size collapsed"),
])
def test_every_run_ends_within_the_limit(law, q0, kwargs, ends_in):
    """Each case reaches the check it names (none is refused up front) and ends there, within the limit."""
    with time_limit(), pytest.raises(SimulationError, match=ends_in) as info:
        simulate(law, q0, **kwargs)
    res = info.value.result  # the trajectory up to the stop, when there is one: finite
    assert res is None or all(np.all(np.isfinite(getattr(res, name))) for name in ("t", "x", "y", "theta", "v"))


def test_a_law_that_turns_nan_past_its_bound_never_returns_nan():
    """A custom law whose value is NaN outside its bound: BoundViolation/SimulationError, or a finite result.

    Before issue 16 this returned status "t_final" with a NaN trajectory (LSODA accepts the NaN step).
    """
    bounds = LAWS["3.9"].bounds

    def law(t, r, gamma, delta, p):
        return 1.0 * r, 5.0 * np.sqrt(np.cos(gamma) - 0.5) + 3.0  # NaN once |gamma| > pi/3: drives it out
    out = outcome(lambda: simulate(custom_law(law, bounds=bounds, t_final=5.0), (-1.0, -1.0, 0.3)))
    if not isinstance(out, str):
        _finite_result(out)


# ----------------------------------------------------------------------------- work budgets of batches and robots

#: stiff batches: (law, reference, parameters) whose steps collapse without the solver giving up
STIFF = [("4.20", "heating", {"xd0": 100.0}), ("4.23", "heating", {"k1": 1e4}), ("3.16", None, {"k2": 1e6}),
         ("4.17", "oscillator", {"k2": 1e5})]


def _stiff_poses(n: int) -> np.ndarray:
    return np.column_stack([np.full(n, -1.0) + np.linspace(0.0, 0.02, n), np.full(n, -1.0), np.zeros(n)])


@pytest.mark.slow
def test_a_large_stiff_batch_ends_in_its_default_budget_within_the_limit():
    """The worst batch found: 2,000 poses, every one stiff and still progressing. It ends with the
    SimulationError of the default budget (pputils.verification.batch.MAX_WORK) within the limit,
    keeping the summaries so far. (A single stiff pose spends the same budget in 3e6 steps of the
    loop, 50-140 s: how long that takes is the benchmarks' business; that the budget stops any size
    is the property test below.)"""
    from pputils.verification.batch import MAX_WORK, BatchResult
    with time_limit(), pytest.raises(SimulationError, match=rf"work budget of max_work = {MAX_WORK} pose-steps") as info:
        simulate_batch("4.20", _stiff_poses(2000), t_final=0.54, reference="heating", xd0=100.0)
    res = info.value.result
    assert isinstance(res, BatchResult) and res.n_work <= MAX_WORK
    assert set(res.status) == {"budget"} and np.all(np.isfinite(res.final_state))
    assert np.all((0 < res.t_stop) & (res.t_stop < 0.54)) and info.value.t == pytest.approx(res.t_stop.min())


def test_batch_work_is_bounded_by_its_budget_whatever_its_size():
    """Any batch size: the work counted (pose-steps) stays within ``max_work``, and most of these
    stiff batches do spend their budget (the run time is the benchmarks' business, not a test's)."""
    tally = Tally()

    @settings(SETTINGS, max_examples=12)
    @given(case=st.sampled_from(STIFF), n=st.sampled_from([1, 3, 50, 400, 3000]),
           max_work=st.integers(20_000, 400_000), t_final=st.floats(0.2, 3.0))
    def prop(case, n, max_work, t_final):
        law, reference, params = case
        try:
            with time_limit():
                res = simulate_batch(law, _stiff_poses(n), t_final=t_final, reference=reference, max_work=max_work,
                                     **params)
        except SimulationError as exc:
            res = exc.result
            assert "max_work" in str(exc) or "stalled" in str(exc), str(exc)
            tally("budget spent")
        else:
            tally("ran")
        assert res.n_work <= max_work
        live = (res.status != "failed")
        assert np.all(np.isfinite(res.final_state[live])) and np.all(np.isfinite(res.t_stop))
    prop()
    tally.assert_share(("budget spent",), 0.5)


def test_a_robot_run_over_its_budget_is_refused_up_front():
    from pputils.beyond.robot import MAX_WORK, run_work, simulate_robot, simulate_robot_batch
    with pytest.raises(ValueError, match=names("max_work = 24000000", r"t_final <= 47\.9")):
        simulate_robot("4.23", Q0, t_final=3600.0, reference="heating")
    with pytest.raises(ValueError, match=r"3000 pose\(s\).*split the batch"):
        simulate_robot_batch("3.16", _stiff_poses(3000), t_final=12.0)
    with pytest.raises(ValueError, match=r"is inf steps of 1 pose"):
        simulate_robot("3.9", Q0, t_final=1.0, dt=5e-324, out_dt=5e-324)
    with pytest.raises(ValueError, match=r"max_work = 0 must be a positive integer"):
        simulate_robot("3.9", Q0, t_final=1.0, max_work=0)
    assert run_work(30.0, 1e-3, 256) <= MAX_WORK  # a task of the limit studies fits


#: the robot model's numeric fields; those taking one value per run of a batch take an array too
ROBOT_NUMBERS = ("wheel_radius", "track", "wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy",
                 "noise_theta", "delay", "control_period", "seed")
ROBOT_ARRAYS = ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay")
#: fields and arguments where None means "no limit" or "the default"
ROBOT_NONE_OK = ("wheel_speed_max", "omega_max", "accel_max", "control_period", "t_final")
#: limits that take inf as "no limit"
ROBOT_LIMITS = ("wheel_speed_max", "omega_max", "accel_max")


@SETTINGS
@given(where=st.sampled_from(ROBOT_NUMBERS + ("t_final", "dt", "out_dt", "k1")), bad=NOT_NUMBERS)
def test_the_robot_model_refuses_every_non_number_naming_it(where, bad):
    """One property for the odd types (strings, bytes, complex, bools, huge ints, objects) in every
    numeric input of the robot model; the odd values found by fuzzing are the cases below."""
    from pputils.beyond.robot import Robot, simulate_robot
    if ((bad is None and where in ROBOT_NONE_OK) or (isinstance(bad, (list, tuple)) and where in ROBOT_ARRAYS)
            or (where in ROBOT_LIMITS and bad == math.inf) or (where == "seed" and type(bad) is int)):
        return  # meaningful there: no limit, one value per run, any integer seed
    field = where in ROBOT_NUMBERS
    with time_limit(5.0), pytest.raises(ValueError) as info:
        simulate_robot("3.16", (-1.0, -1.0, 0.3), Robot(**{where: bad}) if field else Robot(),
                       **({"t_final": 0.05} if field or where != "t_final" else {}), **({} if field else {where: bad}))
    assert where in str(info.value)


def _robot_cases():
    from pputils.beyond.robot import Robot
    one = [  # (robot, kwargs, the name the message must hold): found by fuzzing, each was another error or silent
        (Robot(delay=1e9), {"t_final": 1.0}, "delay"),                # MemoryError (a 14 TiB buffer)
        (Robot(delay=1e300), {"t_final": 1.0}, "delay"),              # "negative dimensions are not allowed"
        (Robot(control_period=1e-300), {}, "control_period"),         # ZeroDivisionError
        (Robot(control_period=[0.1, 0.2]), {}, "control_period"),     # TypeError
        (Robot(seed=-1), {}, "seed"),                                 # numpy's unnamed error
        (Robot(saturation=np.array(["clip"])), {}, "saturation"),     # "truth value of an array is ambiguous"
        (Robot(), {"out_dt": 1e-10}, "out_dt"),                       # "need at least one array to stack"
        (Robot(), {"dt": 1e300}, "dt"),
    ]
    return [pytest.param(r, kw, name, id=f"{name}-{i}") for i, (r, kw, name) in enumerate(one)]


@pytest.mark.parametrize("robot,kwargs,name", _robot_cases())
def test_the_robot_model_refuses_bad_values_naming_them(robot, kwargs, name):
    from pputils.beyond.robot import simulate_robot
    with time_limit(5.0), pytest.raises(ValueError) as info:
        simulate_robot("3.16", (-1.0, -1.0, 0.3), robot, **kwargs)
    assert name in str(info.value)


def test_a_robot_batch_refuses_an_array_of_the_wrong_length():
    from pputils.beyond.robot import Robot, simulate_robot_batch
    with pytest.raises(ValueError, match=r"noise_xy has 3 values for a batch of 2 runs"):
        simulate_robot_batch("3.16", [Q0, Q0], Robot(noise_xy=[0.1, 0.2, 0.3]), t_final=0.5)


def test_turtlesim_tv_refuses_bad_arguments_of_its_studies():
    from pputils.ros.turtlesim_tv import MAX_RATES, break_rate, continuous_gap, run_tv
    with pytest.raises(ValueError, match="law 4.2 has no bound on e3"):    # KeyError 'e3' before
        continuous_gap("4.2", "heating")
    with pytest.raises(ValueError, match="start must be 3 finite numbers"):  # TypeError before
        run_tv("4.20", start=None)
    with pytest.raises(ValueError, match="law 3.16 is not a time-varying"):  # blamed the reference before
        run_tv("3.16")
    for rates in (None, 5, "abc", [], list(range(1, MAX_RATES + 2))):      # TypeError, or minutes of runs
        with pytest.raises(ValueError, match="rates must be a list"):
            break_rate("4.20", "heating", rates)
    for rates, name in (([1j], r"rates\[0\]"), ([10.0, True], r"rates\[1\]"), (["10"], r"rates\[0\]")):
        with pytest.raises(ValueError, match=name):
            break_rate("4.20", "heating", rates)


@SETTINGS
@given(where=st.sampled_from(["rate", "t_final", "dt", "goal_tol", "k1"]), bad=NOT_NUMBERS)
def test_turtlesim_tv_refuses_every_non_number_naming_it(where, bad):
    from pputils.ros.turtlesim_tv import run_tv
    if bad is None and where == "t_final":  # None means "the default" there
        return
    with time_limit(), pytest.raises(ValueError) as info:
        run_tv("4.20", "heating", **{"t_final": 0.2, where: bad})
    assert where in str(info.value)


@pytest.mark.parametrize("kwargs,match", [
    (dict(rate=3e6), "rounds to 0"),                      # looped for ever before
    (dict(t_final=1e9), "MAX_T_FINAL"),                   # MemoryError before
    (dict(t_final=3000.0, rate=1e3), "controller ticks"),  # 3e6 ticks: minutes
    (dict(dt=1e-7), "rounds to 0"),
])
def test_turtlesim_tv_refuses_a_degenerate_event_loop(kwargs, match):
    from pputils.ros.turtlesim_tv import run_tv
    with time_limit(5.0), pytest.raises(ValueError, match=match):
        run_tv("4.20", "heating", **kwargs)


# ----------------------------------------------------------------------------- command line

def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """``pputils.cli.main(argv)`` in-process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), time_limit():
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def _strict_loads(text: str):
    def refuse(name):
        raise AssertionError(f"non-strict JSON literal {name}")
    return json.loads(text, parse_constant=refuse)


def assert_cli_contract(rc: int, out: str, err: str) -> None:
    assert rc in (0, 1, 2), rc
    assert "Traceback" not in err and "Warning" not in err, err
    if rc == 0:
        assert err == "", err
        _strict_loads(out)
    else:
        assert len(err.strip().splitlines()) == 1, err
        assert out == ""


VALID_WORDS = st.one_of(
    st.floats(-3, 3).map(lambda v: f"{v:.3g}"),
    st.sampled_from(["-1", "-1e-3", "-pi/2", "pi", "-0.5*pi", "2**-1", "-(1)", "1e-3", "0", "-0"]),
)
#: words the parser refuses (not numbers, not finite, not real)
ODD_WORDS = st.sampled_from(["1/0", "10**10**10", "1e999", "nan", "inf", "(-1)**0.5", "1j", "True", "x", "", "-", "--",
                             "-h", "-" * 50 + "1", "(" * 300, "9" * 5000, "1e308*10", "__import__('os')"])
#: any finite float as Python prints it (1e+38 m, gains of 1e30): needs the work budget
ANY_FLOAT_WORDS = st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr)
#: mostly numbers as people type them, sometimes nonsense
NUMBER_WORDS = sometimes(ODD_WORDS, VALID_WORDS, 12)


@st.composite
def cli_argv(draw, words=NUMBER_WORDS):
    """Mostly a command line that runs; each part is sometimes wrong (law, size of q0, a word, a
    parameter name, the horizon), so that both the runs and the refusals are exercised."""
    law = draw(sometimes(st.sampled_from(["9.9", "4.20", "", "-1"]), st.sampled_from(LAW_KEYS), 10))
    size = draw(sometimes(st.sampled_from([2, 4]), st.just(3), 10))
    argv = ["simulate", law, "--q0", *draw(st.lists(words, min_size=size, max_size=size))]
    if draw(st.booleans()):
        argv += ["--goal", *draw(st.lists(words, min_size=3, max_size=3))]
    if draw(st.booleans()):
        own = sorted({name for d in LAWS[law].defaults.values() for name in d}) if law in LAWS else ["k1"]
        value = draw(sometimes(words, st.floats(0.5, 3.0).map(lambda v: f"{v:.3g}"), 4))  # gains are positive
        argv += ["--set", f"{draw(sometimes(st.just('zz'), st.sampled_from(own), 10))}={value}"]
    argv += ["--t-final", draw(sometimes(st.one_of(st.sampled_from(["-0.1", "0"]), words),
                                         st.sampled_from(["0.2", "0.05", "0.3"]), 10))]
    try:
        long_horizon = float(argv[-1]) > 2.0
    except ValueError:
        long_horizon = False
    if long_horizon:  # a valid long horizon is not what these tests are about (short runs only)
        argv[-1] = "0.2"
    return argv


def test_cli_exits_0_1_or_2_with_one_line_or_strict_json():
    tally = Tally()

    @settings(SETTINGS, max_examples=100)
    @given(argv=cli_argv())
    def prop(argv):
        got = run_cli(argv)
        tally(f"exit {got[0]}")
        assert_cli_contract(*got)
    prop()
    tally.assert_share(("exit 0", "exit 1"), 0.1)  # exit 0: a run; exit 1: a run that failed


def test_cli_any_float_exits_0_1_or_2_with_one_line_or_strict_json():
    tally = Tally()

    @settings(SETTINGS, max_examples=30)
    @given(argv=cli_argv(sometimes(ANY_FLOAT_WORDS, NUMBER_WORDS, 4)))
    def prop(argv):
        got = run_cli(argv)
        tally(f"exit {got[0]}")
        assert_cli_contract(*got)
    prop()
    tally.assert_share(("exit 0", "exit 1"), 0.05)  # most huge floats are refused up front (MAX_DISTANCE)


@pytest.mark.parametrize("argv,rc,needle", [
    (["simulate", "3.16", "--q0", "-1", "-1", "-pi/2", "--t-final", "0.5"], 0, None),
    (["simulate", "3.3", "--q0", "-1e-3", "-1", "0", "--t-final", "0.5"], 0, None),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--goal", "-0.5", "-1e-1", "-pi", "--t-final", "0.5"], 0, None),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--set", "k1=-1"], 2, "k1 = -1.0 must be a positive"),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--t-final", "10**10**10"], 2, "overflows"),
    (["simulate", "3.3", "--q0", "-1", "-1", "(-1)**0.5"], 2, "complex"),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--t-final", "1e-12"], 2, "below 1e-09 s"),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--csv", "/nonexistent-dir/run.csv", "--t-final", "0.1"], 2,
     "cannot write /nonexistent-dir/run.csv"),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--csv", "/", "--t-final", "0.1"], 2, "cannot write /"),
    (["figures", "--out", "/proc/no-such-dir", "--only", "2.2"], 2, "cannot write figures"),
])
def test_cli_cases_of_the_issue(argv, rc, needle):
    got = run_cli(argv)
    assert_cli_contract(*got)
    assert got[0] == rc, got
    if needle:
        assert needle in got[2]


def test_cli_json_is_strict_and_lists_warnings():
    """Non-finite values are printed as null with a note; captured warnings are listed, not printed."""
    from pputils import cli
    notes: list[str] = []
    assert cli.strict_json({"a": [np.float64("inf"), np.int64(2)], "b": np.bool_(True)}, notes) == \
        {"a": [None, 2], "b": True}
    assert notes == ["a[0] is inf, printed as null"]
    import warnings
    caught = [warnings.WarningMessage(RuntimeWarning("overflow encountered\nin exp"), RuntimeWarning, "f.py", 1)] * 2
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        cli._print_json({"x": math.nan}, caught)
    printed = _strict_loads(out.getvalue())
    assert printed == {"x": None, "notes": ["x is nan, printed as null"],
                       "warnings": ["RuntimeWarning: overflow encountered in exp"]}


@pytest.mark.parametrize("argv,rc,needle", [
    (["simulate", "3.16", "--q0", "-1", "-1", "-pi/2", "--t-final", "0.3"], 0, None),
    (["simulate", "3.3", "--q0", "-1", "-1", "0", "--csv", "/nonexistent-dir/x.csv", "--t-final", "0.1"], 2,
     "No such file or directory"),
    (["simulate", "3.3", "--q0", "1", "1", "9" * 5000], 2, "not a number"),
])
def test_cli_subprocess_one_line_no_traceback(argv, rc, needle):
    """The real process: stderr holds one line (no traceback, no numpy/scipy warning), stdout strict JSON."""
    proc = subprocess.run([sys.executable, "-W", "default", "-m", "pputils", *argv], capture_output=True, text=True,
                          timeout=900)
    assert_cli_contract(proc.returncode, proc.stdout, proc.stderr)
    assert proc.returncode == rc
    if needle:
        assert needle in proc.stderr


def test_public_errors_are_documented():
    """The errors the contract allows are the ones pputils exports."""
    assert issubclass(pputils.BoundViolation, pputils.SimulationError)
    assert issubclass(pputils.SimulationError, RuntimeError)


# ----------------------------------------------------------------------------- Monte Carlo and sweeps (fuzzing pass)

_MC_BAD = [  # (args, kwargs, message): each hung, or raised an undocumented error, before
    (("nope", 4, 0), {}, "unknown law key 'nope'"),
    ((4.20, 4, 0), {}, "must be a string"),
    (("3.16", 4, 0), {"bogus": 1}, "unknown parameter.*bogus"),
    (("3.16", 4, 0, "heating"), {}, "takes no reference"),
    (("4.20", 4, 0, "bogus"), {}, "reference must be"),
    (("3.16", 4, 0), {"k1": "a"}, "parameter k1"),
    (("3.16", 4, 0), {"k1": True}, "parameter k1"),
    (("3.16", 10**9, 0), {}, r"n = 1000000000 is over the limit of 100,000"),
    (("3.16", 0, 0), {}, "n = 0 must be a positive integer"),
    (("3.16", -1, 0), {}, "n = -1 must be a positive integer"),
    (("3.16", 4, -1), {}, "seed = -1 must be a non-negative integer"),
    (("4.2", 4, 0), {}, "law 4.2 guarantees no performance bound"),
    (("3.16", 4, 0), {"rho0_g": 1e-6, "rho_inf_g": 1e-7}, r"10,400 draws tried .* 0 feasible accepted"),
    (("4.20", 4, 0), {"rho_bar": 1e-9}, names("0 feasible accepted", "no feasible start")),
]


@pytest.mark.parametrize("args,kwargs,match", _MC_BAD)
def test_certify_refuses_bad_arguments_naming_them(args, kwargs, match):
    from pputils.verification import montecarlo as mc
    with time_limit(), pytest.raises(ValueError, match=match):
        mc.certify(*args, **kwargs)


@pytest.mark.parametrize("kwargs,match", [
    (dict(box=0), "box = 0.0 must be a positive"),
    (dict(box=math.inf), "box = inf must be finite"),
    (dict(box=1e-3), "r_min = 0.05 must be smaller than box"),
    (dict(r_min=1e9), "r_min = 1e.09 must be smaller than box"),
    (dict(r_min=-1), "r_min = -1.0 must be a finite number >= 0"),
])
def test_sample_poses_refuses_an_empty_box_within_its_budget(kwargs, match):
    from pputils.verification import montecarlo as mc
    with time_limit(), pytest.raises(ValueError, match=match):
        mc.sample_poses("3.16", 4, 0, **kwargs)


def test_sample_poses_draws_the_same_poses_and_counts_its_budget():
    """The budget does not change the draws: the first poses of seed 0 are today's."""
    from pputils.verification import montecarlo as mc
    q, acc = mc.sample_poses("3.16", 5, 0)
    rng = np.random.default_rng(0)
    cand = np.column_stack([rng.uniform(-2, 2, 64), rng.uniform(-2, 2, 64), rng.uniform(-np.pi, np.pi, 64)])
    kept = [c for c in cand if math.hypot(c[0], c[1]) >= 0.05 and mc._feasible("3.16", c, None, {})][:5]
    np.testing.assert_array_equal(q, np.array(kept))
    assert mc.draw_budget(1) == 10_100 and mc.draw_budget(10**5) == mc.MAX_DRAWS == 200_000
    with time_limit(), pytest.raises(ValueError, match="chunk = 0 must be a positive integer"):
        mc.run_batch("3.16", q, chunk=0)


@SETTINGS
@given(where=st.sampled_from(["n", "seed", "chunk"]), bad=st.one_of(NOT_NUMBERS, st.sampled_from([1.5, 0.0, 2.0])))
def test_certify_refuses_every_count_that_is_not_an_integer_naming_it(where, bad):
    """One property for the odd types in the counts of certify (n, seed, chunk); 2.0 is refused
    too (a count is an int, not a float that happens to be whole)."""
    from pputils.verification import montecarlo as mc
    if where in ("seed", "chunk") and type(bad) is int and bad > 0:
        return  # any non-negative integer is a seed; a chunk over n is one task
    kwargs = {"n": 4, "seed": 0, where: bad}
    with time_limit(), pytest.raises(ValueError) as info:
        mc.certify("3.16", **kwargs)
    msg = str(info.value)
    assert f"{where} = " in msg and ("integer" in msg or "over the limit" in msg), msg


_BASE = {"cases": [{"law": "3.9"}], "starts": {"n": 2}, "t_final": 0.2}
_SPEC_BAD = [
    ({"cases": [{"law": "nope"}], "starts": {"n": 1}}, "case 0: unknown law key 'nope'"),
    ({"cases": [{"law": 4.2}]}, "case 0: a law key must be a string"),
    ({"cases": [{"law": "3.16"}], "starts": {"n": 2, "box": 0}}, "starts.box = 0.0 must be a positive"),
    ({"cases": [{"law": "3.16"}], "starts": {"n": 2, "box": 1e-3}}, "r_min = 0.05 must be smaller than box"),
    ({"cases": [{"law": "3.16", "params": {"rho0_g": 1e-6, "rho_inf_g": 1e-7}}], "starts": {"n": 2}},
     "draws tried"),
    ({"cases": [1]}, "case 0 = 1 must be a dict"),
    ({"cases": [None]}, "case 0 = None must be a dict"),
    ({**_BASE, "grid": [1]}, "grid must be a dict"),
    ({"cases": [{"law": "3.9", "params": [1]}]}, "params = \\[1\\] must be a dict"),
    ({"cases": [{"law": "3.9", "params": {"k1": "a"}}]}, "parameter k1 = 'a'"),
    ({"cases": [{"law": "3.9", "params": {"bogus": 1}}]}, "unknown parameter.*bogus"),
    ({"cases": [{"law": "3.9", "reference": "heating"}]}, "takes no reference"),
    ({"cases": [{"law": "4.20", "reference": 3}]}, "reference = 3 must be a string"),
    ({**_BASE, "grid": {"speed_scale": ["a"]}}, names("speed_scale", "'a'", "finite real number")),
    ({**_BASE, "grid": {"delay": ["a"]}}, names("delay", "'a'", "finite real number")),
    ({**_BASE, "grid": {"k1": [None]}}, "null is not allowed for the law parameter k1"),
    ({**_BASE, "grid": {"bogus": [1.0]}}, "unknown parameter.*bogus"),
    ({**_BASE, "robot": {"wheel_speed_max": [1, 2]}}, names("wheel_speed_max", "single")),
    ({**_BASE, "robot": {"saturation": 1}}, "saturation = 1 must be 'clip' or 'scale'"),
    ({"cases": [{"law": "3.9"}], "starts": {"n": 100_000_000}}, names("starts.n = 100000000", "MAX_POSES")),
    ({"cases": [{"law": "3.9"}], "starts": {"n": 100_000}}, names(r"1\.6e\+09 pose-steps", "max_work")),  # 67 tasks of <= 1,500 runs
    ({**_BASE, "max_work": 10}, names(r"1e\+05 pose-steps", "max_work = 10 ")),
    ({**_BASE, "max_work": 0}, "max_work = 0 must be a positive integer"),
    ({**_BASE, "starts": {"n": 2, "seed": -1}}, names("starts.seed = -1", "non-negative integer")),
]


@pytest.mark.parametrize("spec,match", _SPEC_BAD)
def test_sweep_refuses_a_bad_spec_naming_the_entry(spec, match):
    from pputils.beyond import sweep
    with time_limit(), pytest.raises(ValueError, match=match):
        sweep.run_sweep(spec, serial=True)


def test_sweep_null_switches_an_effect_off():
    """null (none) is 0 for delay, tau and noise, no limit for the speed limits; grid None and params None are empty."""
    from pputils.beyond import sweep
    with time_limit():
        table, _ = sweep.run_sweep({**_BASE, "grid": {"delay": [None, 0.01], "speed_scale": [None]},
                                    "robot": {"tau": None}}, serial=True)
        assert table["delay"] == [0.0, 0.0, 0.01, 0.01] and all(math.isnan(v) for v in table["speed_scale"])
        assert len(sweep.expand({**_BASE, "grid": None, "cases": [{"law": "3.9", "params": None}]})) == 1


def test_sweep_default_budget_holds_every_limit_study():
    """SWEEP_MAX_WORK accepts the stored limit studies (their specs are unchanged) with room to spare."""
    from pputils.beyond import limit_studies, sweep
    for spec in limit_studies.specs():
        s = sweep._check_spec(spec)
        grid = s["grid"]
        robot = [n for n in grid if n in sweep.ROBOT_FIELDS or n in sweep.SHORTHANDS]
        n_robot = math.prod(len(grid[n]) for n in robot)
        n_law = math.prod(len(grid[n]) for n in grid if n not in robot)
        sweep._check_sweep_work(s, n_robot, n_law, spec["starts"]["n"])  # within the default
        with pytest.raises(ValueError, match="over its budget"):
            sweep._check_sweep_work({**s, "max_work": 4 * 10**7}, n_robot, n_law, spec["starts"]["n"])


@pytest.mark.parametrize("argv,needle", [
    (["--law", "nope", "--starts", "1"], "unknown law key 'nope'"),
    (["--law", "3.16", "--set", "bogus=1"], "unknown parameter(s) bogus"),
    (["--law", "3.16", "--reference", "heating"], "takes no reference"),
    (["--law", "3.16", "--starts", "100000000"], "over the limit MAX_POSES"),
    (["--law", "3.16", "--starts", "100000"], "over its budget"),
    (["--law", "3.9", "--starts", "2", "--t-final", "0.2", "--max-work", "10"], "max_work = 10"),
    (["--law", "3.9", "--starts", "2", "--t-final", "0.2", "--max-work", "0"], "max_work = 0 must be"),
    (["--law", "3.9", "--grid", "delay=a"], "not a number"),
])
def test_cli_sweep_refuses_bad_input_in_one_line(argv, needle, tmp_path):
    rc, out, err = run_cli(["sweep", *argv, "--out", str(tmp_path / "o.parquet"), "--serial"])
    assert_cli_contract(rc, out, err)
    assert rc == 2 and needle in err, (rc, err)


# ----------------------------------------------------------------------------- second fuzzing pass (issue 16)

def _math_law():
    """A custom law written with plain math: it refuses arrays, so the simulators call it point by point."""
    return custom_law(lambda t, r, g, d, p: (p["k"] * r * math.cos(g), 2.0 * g), params={"k": 1.0})


def test_a_point_by_point_custom_law_is_priced_in_the_batch_budget():
    """3,000 poses of a math-written law over 60 s ran for minutes; now its pose-steps count POINT_WORK
    (at the default budget it ends in ~10-16 s; a tenth of it here)."""
    from pputils.verification.batch import MAX_WORK, POINT_WORK
    q0s = np.random.default_rng(0).uniform(-2, 2, (3000, 3))
    with time_limit(), pytest.raises(SimulationError, match=rf"called once per point.*counts {POINT_WORK}") as info:
        simulate_batch(_math_law(), q0s, t_final=60.0, max_work=MAX_WORK // 10)
    assert info.value.result.n_work <= MAX_WORK // 10


def test_a_point_by_point_custom_law_is_priced_in_the_robot_budget():
    from pputils.beyond.robot import simulate_robot_batch
    with pytest.raises(ValueError, match=r"called once per point"):  # a ValueError: refused before the run
        simulate_robot_batch(_math_law(), np.random.default_rng(0).uniform(-2, 2, (300, 3)), t_final=15.0)


@pytest.mark.parametrize("call,match", [
    (lambda: simulate("3.16", Q0, method=0, t_final=0.2), "method must be one of"),         # TypeError before
    (lambda: simulate("3.16", Q0, method=True, t_final=0.2), "method must be one of"),
    (lambda: simulate(custom_law(lambda t, r, g, d, p: (r * math.cos(g), 2 * g + 0.1),     # TypeError before
                                 bounds=lambda t, p: {"r": (np.zeros(3), np.ones(3))}), (-1.0, -1.0, 0.3)),
     r"the bound on r is \(array"),
    (lambda: simulate(custom_law(lambda t, r, g, d, p: (10 ** 400, 0.0)), Q0, t_final=0.2),  # OverflowError before
     "two real numbers"),
])
def test_second_pass_inputs_are_refused_naming_them(call, match):
    with time_limit(10.0), pytest.raises(ValueError, match=match):
        call()


def test_second_pass_robot_and_study_inputs_are_refused_naming_them():
    from pputils.beyond import sweep
    from pputils.beyond.robot import Robot, run_work, simulate_robot
    from pputils.verification import montecarlo as mc
    cases = [
        (lambda: simulate_robot("3.16", Q0, Robot(wheel_speed_max=10 ** 400)), "wheel_speed_max .* too large"),
        (lambda: sweep.expand({"cases": [{"law": "3.16"}], "starts": {"n": 10 ** 400, "seed": 0}}), "MAX_POSES"),
        (lambda: run_work(10.0, 0.0, 1), "dt = 0.0 must be a positive"),                 # ZeroDivisionError before
        (lambda: Robot().with_(bogus=1), "unknown robot attribute"),                       # TypeError before
        (lambda: Robot(tau="x").sampled, "tau must be a number"),                          # UFuncTypeError before
        (lambda: mc.time_to_goal_map("3.16", n_grid=200), "MAP_MAX_POINTS"),               # minutes before
        (lambda: mc.time_to_goal_map("3.16", n_grid=3, headings=0), "headings must be"),  # TypeError before
        (lambda: mc.run_batch("3.16", None), "q0s must be"),                               # TypeError before
        (lambda: mc.certify("3.16", 2, 0, bins="x"), "bins must be"),                      # TypeError before
    ]
    for call, match in cases:
        with time_limit(10.0), pytest.raises(ValueError, match=match):
            call()
