"""The turtlesim replica (pputils.ros.turtlesim): step semantics, timeout, walls, agreement, determinism."""
import math

import numpy as np
import pytest

import pputils
from pputils.ros import turtlesim as ts


def test_window_and_spawn():
    assert ts.WINDOW == pytest.approx(11.088889, abs=1e-6)
    sim = ts.TurtleSim()
    assert (sim.x, sim.y, sim.theta) == pytest.approx((5.544445, 5.544445, 0.0))
    assert sim.dt == 0.016


def test_heading_is_updated_before_position():
    sim = ts.TurtleSim((5.0, 5.0, 0.0))
    sim.command(ts.Velocity(1.0, 10.0), t=0.0)
    pose = sim.step()
    th = 10.0 * 0.016
    assert pose.theta == pytest.approx(th)
    # position moved along the *new* heading
    assert pose.x == pytest.approx(5.0 + math.cos(th) * 0.016)
    assert pose.y == pytest.approx(5.0 + math.sin(th) * 0.016)
    assert pose.linear_velocity == 1.0 and pose.angular_velocity == 10.0


def test_twist_and_velocity_messages_are_equivalent():
    a, b = ts.TurtleSim(), ts.TurtleSim()
    a.command(ts.Velocity(0.7, -0.3), 0.0)
    b.command(ts.Twist.planar(0.7, -0.3), 0.0)
    for _ in range(10):
        pa, pb = a.step(), b.step()
    assert pa == pb
    with pytest.raises(TypeError):
        a.command((1.0, 2.0), 0.0)


def test_command_times_out_after_one_second():
    sim = ts.TurtleSim()
    sim.command(ts.Velocity(1.0, 0.0), t=0.0)
    moving = [sim.step().linear_velocity for _ in range(62)]   # updates at 0.016 ... 0.992 s
    assert all(v == 1.0 for v in moving)
    pose = sim.step()                                           # update at 1.008 s: command older than 1 s
    assert pose.linear_velocity == 0.0
    x = pose.x
    assert sim.step().x == x


def test_zero_order_hold_keeps_the_last_command():
    sim = ts.TurtleSim((1.0, 1.0, 0.0))
    sim.command(ts.Velocity(0.5, 0.0), 0.0)
    for _ in range(30):
        sim.step()
    assert sim.x == pytest.approx(1.0 + 30 * 0.5 * 0.016)


def test_clamped_at_the_walls():
    sim = ts.TurtleSim((11.0, 0.05, 0.0))
    sim.command(ts.Velocity(5.0, 0.0), 0.0)
    for _ in range(20):
        sim.step()
    assert sim.x == pytest.approx(ts.WINDOW)
    sim = ts.TurtleSim((0.05, 0.05, -math.pi / 2))
    sim.command(ts.Velocity(5.0, 0.0), 0.0)
    for _ in range(5):
        pose = sim.step()
    assert pose.y == 0.0 and 0.0 <= pose.x <= ts.WINDOW


def test_controller_node_rate_and_messages():
    log = ts.run("3.3", rate=10.0, t_final=1.0)
    times = [c[0] for c in log.commands]
    assert times == pytest.approx(np.arange(0.0, 1.0 + 1e-9, 0.1))
    assert len(log.t) == 63 and log.t[-1] == pytest.approx(0.992)
    node = ts.ControllerNode(ts.UnicycleVelocity("3.3"), rate=5.0, message="Twist")
    assert node.timer_callback(0.0) is None                    # no pose yet
    node.pose_callback(ts.Pose(*ts.CENTER))
    msg = node.timer_callback(0.0)
    assert isinstance(msg, ts.Twist) and msg.linear.x > 0


@pytest.mark.parametrize("law", ["3.3", "3.13c"])
def test_matches_simulate_for_small_steps(law):
    """With a 1 ms step and a 1 kHz controller the replica follows the continuous simulation:
    the positions agree within 5 mm over the run (Euler's error is O(dt))."""
    t_final = 6.0
    log = ts.run(law, rate=1000.0, t_final=t_final, dt=0.001)
    res = pputils.simulate(law, ts.CENTER, t_final=t_final, goal=(9.0, 9.0, 0.0), dt=0.001)
    n = min(len(res.t), len(log.t))
    assert np.allclose(res.t[:n], log.t[:n], atol=1e-9)
    dev = np.hypot(res.x[:n] - log.x[:n], res.y[:n] - log.y[:n])
    assert dev.max() < 5e-3


def test_default_step_is_close_to_simulate():
    """At turtlesim's own 16 ms and 62.5 Hz the path of (3.3) stays within 5 cm of the continuous one."""
    log = ts.run("3.3", t_final=8.0)
    res = pputils.simulate("3.3", ts.CENTER, t_final=8.0, goal=(9.0, 9.0, 0.0), dt=0.016)
    n = min(len(res.t), len(log.t))
    assert np.hypot(res.x[:n] - log.x[:n], res.y[:n] - log.y[:n]).max() < 0.05


def test_deterministic():
    a = ts.run("3.16c", rate=31.25, t_final=2.0)
    b = ts.run("3.16c", rate=31.25, t_final=2.0)
    for name in ("t", "x", "y", "theta", "v", "omega"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert a.commands == b.commands and a.bound_break == b.bound_break


def test_low_rate_breaks_a_bound_and_strict_raises():
    log = ts.run("3.5", rate=10.0, t_final=3.0)
    assert log.bound_break is not None and log.bound_break[1] == "r"
    assert ts.run("3.5", rate=62.5, t_final=3.0).bound_break is None
    with pytest.raises(pputils.BoundViolation):
        ts.run("3.5", rate=10.0, t_final=3.0, strict=True)


def test_reaches_the_goal():
    log = ts.run("3.3", t_final=12.0)
    assert log.error()[-1] < 0.01
    assert log.first_arrival(0.05) == pytest.approx(5.6, abs=0.3)
    # the time to goal is a settling time: never before the first arrival at the same tolerance
    assert log.time_to_goal(0.05) >= log.first_arrival(0.05)
    assert log.time_to_goal() == pytest.approx(7.24, abs=0.1)


def test_invalid_rate():
    with pytest.raises(ValueError):
        ts.ControllerNode(ts.UnicycleVelocity("3.3"), rate=0.0)


# ----------------------------------------------------------------------------- degenerate loops (issue 16)

@pytest.mark.parametrize("kwargs,match", [
    (dict(rate=1e7), r"rate = 1e\+07 Hz gives a controller period of 0.1 us, which rounds to 0"),
    (dict(dt=1e-9), r"dt = 1e-09 s rounds to 0 on the replica's 1 us clock"),
    (dict(t_final=math.inf), r"t_final = inf .*finite"),
    (dict(t_final=1e9), r"over the limit MAX_T_FINAL"),
    (dict(t_final=3000.0, dt=1e-4), r"is 3e\+07 simulator steps; at most [0-9.e+]+ are allowed"),
    (dict(on_violation="ignore"), r"on_violation must be"),
])
def test_degenerate_event_loops_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ts.run("3.5", **kwargs)


def test_huge_gain_stops_the_controller_not_the_loop():
    log = ts.run("3.16", t_final=2.0, k2=1e200)
    assert log.failed_at is not None
    assert all(np.all(np.isfinite(a)) for a in (log.x, log.y, log.theta, log.v, log.omega))


def test_on_violation_raise_keeps_the_log():
    with pytest.raises(pputils.BoundViolation) as info:
        ts.run("3.16", rate=2.0, t_final=6.0, on_violation="raise")
    log = info.value.result
    assert isinstance(log, ts.TurtleLog) and log.bound_break == (info.value.t, info.value.coordinate)
