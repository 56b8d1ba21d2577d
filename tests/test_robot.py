"""The robot with limits (pputils.beyond.robot): equal to simulate() with every limit off, each limit does what it says."""
import math
import os

import numpy as np
import pytest

from pputils import data
import pputils
from pputils.beyond.robot import IDEAL, PIONEER_3DX, Robot, saturate, simulate_robot, simulate_robot_batch, wheel_speeds

Q0 = (-1.0, -1.0, 0.0)


def _pose_err(a, b, mask=None):
    n = min(len(a.t), len(b.t))
    e = np.maximum.reduce([np.abs(a.x[:n] - b.x[:n]), np.abs(a.y[:n] - b.y[:n]), np.abs(a.theta[:n] - b.theta[:n])])
    if mask is not None:
        e = e[mask[:n]]
    return float(e.max())


@pytest.mark.parametrize("law,ref,t_final", [("3.9", None, 3.0), ("3.16c", None, 1.0), ("4.20", "oscillator", 3.0),
                                             ("4.23", "heating", 3.0)])
def test_limits_off_equals_simulate(law, ref, t_final):
    """Ideal controller, every limit off: the RK4 fixed-step run is the closed loop of simulate()."""
    a = pputils.simulate(law, Q0, t_final=t_final, reference=ref)
    b = simulate_robot(law, Q0, IDEAL, t_final=t_final, reference=ref, r_stop=0.0)
    assert not b.extra["sampled"]
    # the polar angles are ill-conditioned as r -> 0 (see pputils.simulation): compare while r > 1 mm
    mask = a.r > 1e-3 if a.coords.get("r") is not None else None
    assert _pose_err(a, b, mask) < 1e-6
    n = min(len(a.t), len(b.t))
    keep = np.ones(n, bool) if mask is None else mask[:n]
    for name, (lo, hi) in a.bounds.items():
        ma = np.minimum(a.coords[name][:n] - lo[:n], hi[:n] - a.coords[name][:n])[keep]
        mb = np.minimum(b.coords[name][:n] - b.bounds[name][0][:n], b.bounds[name][1][:n] - b.coords[name][:n])[keep]
        assert np.max(np.abs(ma - mb)) < 1e-6


def test_sampled_controller_converges_to_simulate():
    """Sample-and-hold with period h, no limits: the error to simulate() is first order in h."""
    a = pputils.simulate("3.9", Q0, t_final=3.0)
    errs = []
    for h in (4e-3, 2e-3):
        b = simulate_robot("3.9", Q0, IDEAL.with_(control_period=h), t_final=3.0, dt=h / 2)
        assert b.extra["sampled"]
        errs.append(_pose_err(a, b))
    assert errs[0] < 2e-2
    assert 1.6 < errs[0] / errs[1] < 2.5


def test_saturation_clip_and_scale():
    v, w = np.array([2.0, 0.5, -3.0]), np.array([1.0, 10.0, -2.0])
    for mode in ("clip", "scale"):
        rb = Robot(track=0.33, wheel_speed_max=1.2, saturation=mode)
        vs, ws = saturate(rb, v, w)
        vr, vl = wheel_speeds(vs, ws, 0.33)
        assert np.all(np.abs(vr) <= 1.2 + 1e-12) and np.all(np.abs(vl) <= 1.2 + 1e-12)
    vs, ws = saturate(Robot(track=0.33, wheel_speed_max=1.2, saturation="scale"), v, w)
    np.testing.assert_allclose(vs / ws, v / w)  # scaling keeps the curvature
    vs, ws = saturate(Robot(omega_max=math.radians(300)), v, w)
    assert np.all(np.abs(ws) <= math.radians(300)) and np.array_equal(vs, v)
    vs, ws = saturate(Robot(track=0.33, wheel_speed_max=100.0), v, w)  # within the limit: unchanged
    np.testing.assert_allclose((vs, ws), (v, w))


def test_pioneer_wheels_stay_within_spec():
    res = simulate_robot("3.16c", Q0, PIONEER_3DX, t_final=2.0)
    vr, vl = wheel_speeds(res.v, res.omega, PIONEER_3DX.track)
    assert np.max(np.abs(vr)) <= 1.2 + 1e-9 and np.max(np.abs(vl)) <= 1.2 + 1e-9
    assert np.max(np.abs(res.omega)) <= math.radians(300) + 1e-9
    # ... while the law asked for far more (the thesis' gains)
    assert res.extra["summary"].peak_demand[0] > 5.0


def test_delay_holds_the_first_command_back():
    d = 0.05
    res = simulate_robot("3.9", Q0, IDEAL.with_(delay=d, control_period=0.01), t_final=0.2, out_dt=0.01)
    before = res.t < d - 1e-9
    assert np.all(res.v[before] == 0.0)
    assert res.v[np.searchsorted(res.t, d)] != 0.0


def test_first_order_lag():
    tau = 0.2
    res = simulate_robot("3.9", Q0, IDEAL.with_(tau=tau, control_period=1e-3), t_final=0.4, out_dt=1e-3)
    i = int(np.searchsorted(res.t, tau))
    # the command barely changes over tau; the applied speed reaches ~ 1 - 1/e of it
    ratio = res.v[i] / res.extra["v_cmd"][i]
    assert 0.58 < ratio < 0.68


def test_accel_limit():
    a = 0.5
    res = simulate_robot("3.9", Q0, IDEAL.with_(accel_max=a), t_final=1.0, out_dt=1e-3)
    dv = np.diff(res.v) / 1e-3
    assert np.max(np.abs(dv)) <= a + 1e-6


def test_noise_is_seeded():
    rb = IDEAL.with_(noise_xy=0.01, noise_theta=0.01, control_period=0.01, seed=3)
    a = simulate_robot("3.9", Q0, rb, t_final=1.0)
    b = simulate_robot("3.9", Q0, rb, t_final=1.0)
    c = simulate_robot("3.9", Q0, rb.with_(seed=4), t_final=1.0)
    assert np.array_equal(a.x, b.x) and not np.array_equal(a.x, c.x)
    meas = a.extra["measured"]
    assert 0.003 < np.std(meas[0][:50] - a.x[:50]) < 0.03


def test_batch_equals_single_runs():
    q = np.array([[-1.0, -1.0, 0.0], [1.0, -0.5, 0.3]])
    rb = PIONEER_3DX.with_(control_period=0.01, delay=np.array([0.0, 0.02]))
    batch = simulate_robot_batch("4.20", q, rb, t_final=3.0, reference="oscillator", goal_tol=0.01)
    for i in range(2):
        one = simulate_robot("4.20", q[i], rb.with_(delay=float(rb.delay[i])), t_final=3.0, reference="oscillator",
                             goal_tol=0.01)
        s = one.extra["summary"]
        assert batch.rel_margin[i] == pytest.approx(s.rel_margin[0], abs=1e-12)
        assert batch.peak_demand[i] == pytest.approx(s.peak_demand[0], abs=1e-12)


@pytest.mark.parametrize("kwargs,match", [
    ({"delay": -0.1}, "delay"), ({"delay": 0.0015}, "delay .* whole multiple"), ({"tau": float("nan")}, "tau"),
    ({"wheel_speed_max": 0.0}, "wheel_speed_max"), ({"saturation": "soft"}, "saturation"),
    ({"control_period": 0.0025}, "control_period"), ({"track": -1.0}, "track"), ({"noise_xy": -1e-3}, "noise_xy"),
    ({"accel_max": -2.0}, "accel_max"), ({"seed": 1.5}, "seed")])
def test_bad_robot_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate_robot("3.9", Q0, Robot(**kwargs), t_final=0.1)


def test_bad_law_and_input():
    with pytest.raises(ValueError, match="DFL"):
        simulate_robot("2.19", Q0, t_final=0.1)
    with pytest.raises(ValueError, match="k3"):
        simulate_robot("3.5", Q0, k3=0.5, t_final=0.1)
    with pytest.raises(ValueError, match="one number"):
        simulate_robot("3.9", Q0, Robot(delay=np.array([0.0, 0.01])), t_final=0.1)
    with pytest.raises(ValueError, match="dt"):
        simulate_robot("3.9", Q0, dt=-1.0)


def test_import_pputils_loads_no_dask():
    import subprocess
    import sys
    code = "import sys, pputils, pputils.beyond.robot; print('dask' in sys.modules, 'pyarrow' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


DATA = str(data.FOLDER / "limits.parquet")


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists(DATA), reason="book/data/limits.parquet not generated")
def test_stored_limit_studies_recompute():
    """Recompute part of two stored tasks of the limit studies (scripts/limit_studies.py) and compare.

    Delay scans have no noise, so the rows are reproducible, with one limit measured here: a run
    that crossed its bound under the 200 ms delay goes on moving chaotically (the delay destabilizes
    the loop), and there a last-bit difference of another CPU's numpy SIMD loops grows to O(1)
    (final errors 0.008 against 2.99, for data made on another machine and recomputed on an AVX2
    one). Every other row agrees to 1e-9. So a row that did not cross must match to 1e-9, and a
    row that crossed must match in that it crossed. The stored rows were run in tasks of another
    size (the rows of a case are matched by start and delay, not by task).
    """
    from pputils.beyond import limit_studies as ls
    from pputils.beyond import sweep
    cols, meta = ls.load(DATA)
    assert [s["study"] for s in meta["studies"]] == [s["study"] for s in ls.specs()]
    assert meta["n_rows"] == len(cols["task"])
    for study, case in (("delay-polar", 1), ("delay-tv", 3)):
        spec = next(s for s in meta["studies"] if s["study"] == study)
        assert spec == next(s for s in ls.specs() if s["study"] == study)
        rows = sweep._concat([sweep.run_task(t) for t in sweep.expand(spec) if t["case"] == case])
        assert len(rows["task"]) == 6 * 32  # every delay level x every start of the case
        for k in range(len(rows["task"])):
            m = ((cols["study"].astype(str) == study) & (cols["case"] == case)
                 & (cols["start"] == rows["start"][k]) & np.isclose(cols["delay"], rows["delay"][k]))
            assert m.sum() == 1
            j = int(np.flatnonzero(m)[0])
            assert rows["crossed"][k] == bool(cols["crossed"][j])
            if rows["crossed"][k]:
                continue
            for name in ("rel_margin", "peak_demand", "time_to_goal", "final_error"):
                np.testing.assert_allclose(rows[name][k], float(cols[name][j]), rtol=1e-9, atol=1e-12,
                                           equal_nan=True)
        assert sum(not c for c in rows["crossed"]) >= len(rows["crossed"]) // 2  # most rows are compared
        assert any(rows["crossed"]) or study == "delay-polar"  # the 200 ms delay breaks (4.23)
