"""A small replica of ROS turtlesim and of the thesis' controller node (chapter 5), without ROS.

What is replicated (facts about ROS 1 turtlesim, not its code):

* the window is 500 x 500 px at 45 px/m, i.e. ``WINDOW`` = 11.088889 m square, and the
  default turtle starts at its centre (5.544445, 5.544445, 0);
* the simulator advances in fixed steps of ``DT`` = 0.016 s: it updates the heading
  first, theta += omega dt, then the position with the *new* heading,
  x += v cos(theta) dt, y += v sin(theta) dt, and clamps x, y to [0, WINDOW];
* it holds the last velocity command (zero-order hold) and zeroes it when no command
  has arrived for ``TIMEOUT`` = 1 s;
* after every step it publishes a :class:`Pose` (x, y, theta, linear_velocity,
  angular_velocity).

The controller side follows appendix E of the thesis: :class:`UnicycleVelocity` turns a
pose and the controller's clock into (v, omega) for a law of :mod:`pputils.laws`, and
:class:`ControllerNode` subscribes to the pose, runs at its own rate and publishes a
:class:`Velocity` (ROS Fuerte, the thesis' version) or a :class:`Twist` (Hydro and later).

:func:`run` is a deterministic discrete-event loop (integer microseconds, no threads and
no wall clock) that interleaves the two "nodes" and records the pose log. Each simulator
update at time t_k uses the last command received before t_k; at equal times the
simulator updates first, so the controller reads the pose just published and its command
drives the following updates (zero transport delay otherwise).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..families import FAMILIES, closed_loop
from ..kinematics import goal_error, to_goal_frame, unicycle, wrap
from ..simulation import (MAX_T_FINAL, BoundViolation, first_arrival, prepare,
                         settling_time)

__all__ = ["WINDOW", "CENTER", "DT", "TIMEOUT", "Pose", "Velocity", "Vector3", "Twist", "TurtleSim",
           "UnicycleVelocity", "ControllerNode", "TurtleLog", "run"]

#: side of the turtlesim window in metres, as turtlesim reports it (a 500 x 500 px window at 45 px/m)
WINDOW = 11.088889
#: where the default turtle spawns
CENTER = (5.544445, 5.544445, 0.0)
#: fixed simulator step (s)
DT = 0.016
#: a command older than this is dropped (s)
TIMEOUT = 1.0
#: the controller refuses (as a failure) a |v| or |omega| over this: the turtle's pose would overflow
MAX_INPUT = 1e100


# ----------------------------------------------------------------------------- messages

@dataclass(frozen=True)
class Pose:
    """``turtlesim/Pose``."""

    x: float
    y: float
    theta: float
    linear_velocity: float = 0.0
    angular_velocity: float = 0.0


@dataclass(frozen=True)
class Velocity:
    """``turtlesim/Velocity`` (ROS Fuerte, topic ``/turtle1/command_velocity``)."""

    linear: float
    angular: float


@dataclass(frozen=True)
class Vector3:
    """``geometry_msgs/Vector3``."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class Twist:
    """``geometry_msgs/Twist`` (Hydro and later, topic ``/turtle1/cmd_vel``); turtlesim reads linear.x, angular.z."""

    linear: Vector3 = Vector3()
    angular: Vector3 = Vector3()

    @classmethod
    def planar(cls, v: float, omega: float) -> "Twist":
        return cls(Vector3(x=v), Vector3(z=omega))


def command_of(msg: "Velocity | Twist") -> tuple[float, float]:
    """(v, omega) carried by either command message."""
    if isinstance(msg, Velocity):
        return float(msg.linear), float(msg.angular)
    if isinstance(msg, Twist):
        return float(msg.linear.x), float(msg.angular.z)
    raise TypeError(f"expected a Velocity or Twist message, got {type(msg).__name__}")


# ----------------------------------------------------------------------------- simulator

class TurtleSim:
    """The turtlesim node: fixed-step unicycle with zero-order hold, timeout and wall clamping.

    Parameters
    ----------
    pose : (x, y, theta)
        Spawn pose; default the window centre.
    dt : float
        Step (s); 0.016 as in turtlesim. Smaller values are for tests only.
    timeout : float
        Age (s) after which the held command is zeroed.
    """

    def __init__(self, pose=CENTER, dt: float = DT, timeout: float = TIMEOUT):
        self.x, self.y, self.theta = checks.pose(pose, "pose")
        self.dt, self.timeout = checks.positive(dt, "dt"), checks.nonnegative(timeout, "timeout")
        self.t = 0.0
        self.v = self.omega = 0.0
        self.last_command = -math.inf

    def command(self, msg: "Velocity | Twist", t: float | None = None) -> None:
        """Subscriber callback of the command topic: hold ``msg`` from now on.

        Parameters
        ----------
        msg : Velocity or Twist
            The command.
        t : float, optional
            Time (s) it arrived; default the simulator's clock.
        """
        self.v, self.omega = command_of(msg)
        self.last_command = self.t if t is None else checks.real(t, "t")

    def step(self) -> Pose:
        """Advance one step of ``dt`` and return the pose that turtlesim publishes.

        The step is the update computed at time ``t + dt`` with the command held then:
        a command older than ``timeout`` at that time is dropped first.
        """
        if self.t + self.dt - self.last_command > self.timeout:
            self.v = self.omega = 0.0
        self.theta = wrap(self.theta + self.omega * self.dt)
        dx, dy, _ = unicycle(self.theta, self.v, self.omega)
        self.x = min(max(self.x + dx * self.dt, 0.0), WINDOW)
        self.y = min(max(self.y + dy * self.dt, 0.0), WINDOW)
        self.t += self.dt
        return self.pose

    @property
    def pose(self) -> Pose:
        return Pose(self.x, self.y, self.theta, self.v, self.omega)


# ----------------------------------------------------------------------------- controller


def _pose(q0, start) -> tuple:
    """``q0`` when given, else ``start`` (the older keyword for the initial pose), checked."""
    return checks.pose(start if q0 is None else q0, "start" if q0 is None else "q0")


class UnicycleVelocity:
    """The law, as the thesis' ``UnicycleVelocity`` class: (v, omega) from a pose and the clock.

    The parameters are resolved by :func:`pputils.simulation.prepare` (so ``rho0_r = 2 r0``
    is computed from the initial pose, as ``init`` does in appendix E); the law is then
    evaluated by :func:`pputils.families.closed_loop` at the measured pose. Laws with an
    internal state (the chapter-4 reference generators, the DFL integrator) integrate it
    with explicit Euler steps between calls. The performance functions rho(t) use the
    controller's own clock ``t``.

    Parameters
    ----------
    law : str
        A key of :data:`pputils.LAWS`.
    start, goal : (x, y, theta)
        Initial pose (for the parameter defaults) and goal pose, in the window frame.
    q0 : (x, y, theta), optional
        The initial pose under the name the rest of pputils uses (replaces ``start``).
    reference : str, optional
        Desired-velocity generator of a chapter-4 law.
    goal_tol : float
        :meth:`is_goal_reached` when |position error| + |heading error| < goal_tol.
    r_stop : float
        Polar laws only: the polar coordinates (3.1) are undefined at r = 0, so the
        controller stops (publishes zero) once r < r_stop, as :func:`pputils.simulate`
        stops at its singular event. Set 0 to keep driving.
    **params
        Law parameters (defaults: the thesis settings).
    """

    def __init__(self, law: str, start=CENTER, goal=(9.0, 9.0, 0.0), reference: str | None = None,
                 goal_tol: float = 1e-3, r_stop: float = 1e-3, *, q0=None, **params):
        start, goal = _pose(q0, start), checks.pose(goal, "goal")
        goal_tol, r_stop = checks.nonnegative(goal_tol, "goal_tol"), checks.nonnegative(r_stop, "r_stop")
        self.setup = prepare(law, start, goal, reference, None, **checks.params(params))
        self.r_stop = r_stop if "singular" in FAMILIES[self.setup.law.family].events else 0.0
        self.law = self.setup.law
        self.goal = self.setup.goal
        self.goal_tol = goal_tol
        self.aux = np.array(self.setup.y0[3:], dtype=float)
        self.t_last: float | None = None
        self.coords: dict = {}

    def _state(self, pose: Pose) -> np.ndarray:
        xg, yg, thg = to_goal_frame(pose.x, pose.y, pose.theta, self.goal)
        return np.array([xg, yg, wrap(thg), *self.aux])

    def error(self, pose: Pose) -> float:
        """|position error| + |heading error| (the thesis' ``getError``).

        Parameters
        ----------
        pose : Pose
            Measured pose.

        Returns
        -------
        float
            The error (m + rad).
        """
        xg, yg, thg = to_goal_frame(pose.x, pose.y, pose.theta, self.goal)
        return float(goal_error(xg, yg, thg))

    def is_goal_reached(self, pose: Pose) -> bool:
        """True at the goal (error < goal_tol) or, for a polar law, at the singular point r < r_stop.

        Parameters
        ----------
        pose : Pose
            Measured pose.

        Returns
        -------
        bool
        """
        if self.error(pose) < self.goal_tol:
            return True
        xg, yg, _ = to_goal_frame(pose.x, pose.y, pose.theta, self.goal)
        return bool(math.hypot(xg, yg) < self.r_stop)

    def calculate(self, pose: Pose, t: float) -> tuple[float, float]:
        """(v, omega) of the law at ``pose`` and controller time ``t``; (0, 0) at the goal.

        Parameters
        ----------
        pose : Pose
            Measured pose.
        t : float
            Controller clock (s).

        Returns
        -------
        tuple of 2 float
            (v, omega).

        Raises
        ------
        FloatingPointError
            The law gives a non-finite input (e.g. a barrier has been crossed between samples),
            or one over :data:`MAX_INPUT`.
        """
        try:
            with np.errstate(all="ignore"):
                if self.t_last is not None and self.aux.size:
                    y = self._state(pose)
                    rates = closed_loop(self.setup, self.t_last, y)[2]
                    self.aux = self.aux + (t - self.t_last) * np.asarray(rates, dtype=float)
                self.t_last = t
                if self.is_goal_reached(pose):
                    return 0.0, 0.0
                v, w, _, coords = closed_loop(self.setup, t, self._state(pose))
        except (ValueError, ArithmeticError) as exc:  # math.cos(inf) and the like
            if not (isinstance(exc, ArithmeticError) or "math domain error" in str(exc)):
                raise
            raise FloatingPointError(f"law {self.law.key} gives a non-finite input at t = {t:.3f} s") from None
        self.coords = {k: float(c) for k, c in coords.items()}
        if not (math.isfinite(v) and math.isfinite(w)):
            raise FloatingPointError(f"law {self.law.key} gives a non-finite input at t = {t:.3f} s")
        if max(abs(v), abs(w)) > MAX_INPUT:
            raise FloatingPointError(f"law {self.law.key} gives an input over {MAX_INPUT:.0e} at t = {t:.3f} s "
                                     f"(v = {v:.3g}, omega = {w:.3g}): a gain is far too large")
        return float(v), float(w)

    def bounds(self, t: float) -> dict:
        """The law's performance bounds at time t (empty for an unbounded law).

        Parameters
        ----------
        t : float
            Controller clock (s).

        Returns
        -------
        dict
            ``{coordinate: (lower, upper)}``.
        """
        if self.law.bounds is None:
            return {}
        return {k: (float(lo), float(hi)) for k, (lo, hi) in self.law.bounds(t, self.setup.p).items()}


class ControllerNode:
    """The thesis' ``UnicycleVelocityControllerNode``: subscribes to the pose, publishes commands at ``rate`` Hz.

    Parameters
    ----------
    controller : UnicycleVelocity
    rate : float
        Timer rate of the node (Hz).
    message : {"Velocity", "Twist"}
        Fuerte's ``turtlesim/Velocity`` (default, as in the thesis) or Hydro's ``geometry_msgs/Twist``.
    on_failure : {"stop", "raise"}
        If the law fails (non-finite input): publish zero velocity from then on, or raise.
    """

    def __init__(self, controller: UnicycleVelocity, rate: float = 62.5, message: str = "Velocity",
                 on_failure: str = "stop"):
        rate = checks.positive(rate, "rate (Hz)")
        if message not in ("Velocity", "Twist"):
            raise ValueError(f"message must be 'Velocity' or 'Twist', got {message!r}")
        self.controller, self.rate, self.message, self.on_failure = controller, float(rate), message, on_failure
        self.last_pose: Pose | None = None
        self.failed_at: float | None = None
        self.failure = ""

    def pose_callback(self, msg: Pose) -> None:
        """Subscriber callback of the pose topic: remember the latest pose.

        Parameters
        ----------
        msg : Pose
            The pose turtlesim published.
        """
        self.last_pose = msg

    def timer_callback(self, t: float) -> "Velocity | Twist | None":
        """Compute and return the command to publish (None before the first pose).

        Parameters
        ----------
        t : float
            Controller clock (s).

        Returns
        -------
        Velocity or Twist or None
        """
        if self.last_pose is None:
            return None
        v, w = 0.0, 0.0
        if self.failed_at is None:
            try:
                v, w = self.controller.calculate(self.last_pose, t)
            except FloatingPointError as exc:
                if self.on_failure == "raise":
                    raise
                self.failed_at, self.failure = t, str(exc)
        return Velocity(v, w) if self.message == "Velocity" else Twist.planar(v, w)


# ----------------------------------------------------------------------------- event loop

@dataclass
class TurtleLog:
    """What the loop recorded. Pose arrays are sampled after every simulator step (t = k dt)."""

    law: str
    rate: float
    goal: tuple
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    commands: list = field(default_factory=list)
    bound_break: tuple | None = None   # (t, coordinate) of the first sample outside a bound
    margins: dict = field(default_factory=dict)
    failed_at: float | None = None
    params: dict = field(default_factory=dict)
    q0: tuple = CENTER
    reference: str | None = None

    def freeze(self) -> "TurtleLog":
        """Make the log read-only (arrays ``writeable=False``) and return it (the figures cache logs)."""
        for name in ("t", "x", "y", "theta", "v", "omega"):
            getattr(self, name).flags.writeable = False
        self.commands = tuple(self.commands)
        return self

    def error(self) -> np.ndarray:
        """|position error| + |heading error| of every logged pose (:func:`pputils.kinematics.goal_error`)."""
        xg, yg, thg = to_goal_frame(self.x, self.y, self.theta, self.goal)
        return goal_error(xg, yg, thg)

    def time_to_goal(self, tol: float = 0.01) -> float | None:
        """The book's time to goal: the time after which the pose error stays below ``tol``.

        The one definition, :func:`pputils.simulation.settling_time` (linear interpolation
        between the logged steps), as ``SimulationResult.time_to_goal``.

        Parameters
        ----------
        tol : float
            Pose-error threshold (m + rad).

        Returns
        -------
        float or None
            The time (s), None if the error ends above ``tol``.
        """
        return settling_time(self.t, self.error(), tol)

    def first_arrival(self, tol: float = 0.01) -> float | None:
        """First time the pose error is below ``tol`` (it may leave again): not the time to goal.

        Parameters
        ----------
        tol : float
            Pose-error threshold (m + rad).

        Returns
        -------
        float or None
            The time (s, interpolated between logged steps), None if never.
        """
        return first_arrival(self.t, self.error(), tol)


def _bound_coords(ctl: UnicycleVelocity, t: np.ndarray, x, y, theta) -> dict:
    """The bounded coordinates along the logged poses (recomputed from the poses, vectorised)."""
    xg, yg, thg = to_goal_frame(x, y, theta, ctl.goal)
    Y = np.vstack([xg, yg, wrap(thg)] + [np.zeros_like(t)] * ctl.aux.size)
    with np.errstate(all="ignore"):
        coords = closed_loop(ctl.setup, t, Y)[3]
    return coords


def run(law: str, rate: float = 62.5, t_final: float = 10.0, start=CENTER, goal=(9.0, 9.0, 0.0),
        reference: str | None = None, dt: float = DT, message: str = "Velocity", goal_tol: float = 1e-3,
        r_stop: float = 1e-3, strict: bool = False, on_violation: str = "return", *, q0=None,
        **params) -> TurtleLog:
    """Run turtlesim and the controller node together for ``t_final`` seconds.

    Parameters
    ----------
    law : str
        A key of :data:`pputils.LAWS` (chapter 5 uses 3.3, 3.5, 3.13, 3.16).
    rate : float
        Controller rate (Hz). The simulator runs at 1/dt = 62.5 Hz whatever the rate.
    t_final : float
        Simulated time (s).
    q0, goal : (x, y, theta)
        Spawn pose of the turtle (default: the window centre, as turtlesim) and goal pose
        (window frame). ``start`` is the older name of ``q0``.
    start : (x, y, theta), optional
        The spawn pose under its older keyword (m, m, rad, window frame); default
        :data:`CENTER`. Used only when ``q0`` is not given (``q0`` wins when both are).
    reference : str, optional
        Generator of a chapter-4 law.
    dt : float
        Simulator step (0.016 s as turtlesim).
    message : {"Velocity", "Twist"}
    goal_tol : float
        The controller publishes zero once |position error| + |heading error| < goal_tol.
    r_stop : float
        Polar laws: the controller also publishes zero once r < r_stop (see :class:`UnicycleVelocity`).
    on_violation : {"return", "raise"}
        A logged pose outside a bound is recorded in ``bound_break`` (default: the chapter-5
        figures show such runs), or raises :class:`~pputils.BoundViolation` with the log in
        ``.result``. ``strict=True`` is the same as ``on_violation="raise"``.
    strict : bool, optional
        True raises :class:`~pputils.BoundViolation` for a logged pose outside a bound, as
        ``on_violation="raise"`` does; default False (``on_violation`` decides).
    **params
        Law parameters.

    Returns
    -------
    TurtleLog

    Raises
    ------
    ValueError
        For a loop that would be degenerate or too long: a simulator step or a controller
        period under one microsecond (the loop's clock), t_final not finite, over
        :data:`pputils.simulation.MAX_T_FINAL` or shorter than one step, or more than
        :data:`EVENT_LOOP_MAX` simulator steps or controller ticks.
    """
    if on_violation not in ("raise", "return"):
        raise ValueError(f"on_violation must be 'raise' or 'return', got {on_violation!r}")
    strict = strict or on_violation == "raise"
    sim_period, ctl_period, end = clock(rate, t_final, dt)
    start = _pose(q0, start)
    ctl = UnicycleVelocity(law, start, goal, reference, goal_tol, r_stop, **params)
    sim = TurtleSim(start, dt=dt)
    node = ControllerNode(ctl, rate, message)
    us = US
    node.pose_callback(sim.pose)  # the first pose is latched before the first timer tick
    n = end // sim_period
    t = np.zeros(n + 1); xs = np.zeros(n + 1); ys = np.zeros(n + 1); th = np.zeros(n + 1)
    vs = np.zeros(n + 1); ws = np.zeros(n + 1)
    t[0], xs[0], ys[0], th[0] = 0.0, sim.x, sim.y, sim.theta
    commands = []
    next_sim, next_ctl, k = sim_period, 0, 0
    while True:
        if next_ctl < next_sim and next_ctl <= end:  # controller tick (strictly before the next step)
            tc = next_ctl / us
            msg = node.timer_callback(tc)
            if msg is not None:
                sim.command(msg, tc)
                commands.append((tc, *command_of(msg)))
            next_ctl += ctl_period
            continue
        if next_sim > end:
            break
        sim.t = (next_sim - sim_period) / us  # exact clock (no drift from repeated adds)
        pose = sim.step()
        sim.t = next_sim / us
        k += 1
        t[k], xs[k], ys[k], th[k], vs[k], ws[k] = sim.t, pose.x, pose.y, pose.theta, pose.linear_velocity, \
            pose.angular_velocity
        node.pose_callback(pose)
        next_sim += sim_period
    log = TurtleLog(ctl.law.key, float(rate), ctl.goal, t[:k + 1], xs[:k + 1], ys[:k + 1], th[:k + 1],
                    vs[:k + 1], ws[:k + 1], commands, failed_at=node.failed_at,
                    params={k_: v for k_, v in ctl.setup.p.items() if k_ not in ("sx", "sy")},
                    q0=tuple(start), reference=ctl.setup.reference)
    _check_bounds(log, ctl, strict)
    return log


#: the event loop's clock: integer microseconds
US = 1_000_000


#: most simulator steps, and controller ticks, of one turtlesim run
EVENT_LOOP_MAX = 200_000

def check_clock(rate: float, dt: float, t_final: float, *, limit: int = EVENT_LOOP_MAX) -> None:
    """A turtlesim timing its integer-microsecond event loop can run in at most ``limit`` steps and ticks.

    Examples
    --------
    >>> check_clock(3e6, 0.016, 10.0)
    Traceback (most recent call last):
        ...
    ValueError: rate = 3e+06 Hz gives a controller period of 0.333 us, which rounds to 0 on the replica's 1 us clock: the rate must be < 2e+06 Hz
    """
    if not (t_final * 1e6 < 2.0 ** 62 and dt <= t_final):
        raise ValueError(f"t_final = {t_final:g} s and dt = {dt:g} s: the horizon must hold at least one "
                         "simulator step and fit the replica's integer microsecond clock")
    if not round(dt * 1e6) >= 1:  # round half to even: 0.5 us rounds to 0
        raise ValueError(f"dt = {dt:g} s rounds to 0 on the replica's 1 us clock: it must be > 5e-07 s")
    if not 1e6 / rate < 2.0 ** 62:
        raise ValueError(f"rate = {rate:g} Hz gives a controller period that does not fit the replica's "
                         "integer microsecond clock: the rate must be >= 1e-12 Hz")
    if not round(1e6 / rate) >= 1:
        raise ValueError(f"rate = {rate:g} Hz gives a controller period of {1e6 / rate:.3g} us, which rounds to 0 "
                         f"on the replica's 1 us clock: the rate must be < 2e+06 Hz")
    steps = t_final / (round(dt * 1e6) / 1e6)
    if not steps <= limit:
        raise ValueError(f"t_final = {t_final:g} s with dt = {dt:g} s is {steps:.3g} simulator steps; "
                         f"at most {limit:.3g} are allowed: shorten t_final or lengthen dt")
    ticks = t_final * 1e6 / round(1e6 / rate)
    if not ticks <= limit:
        raise ValueError(f"t_final = {t_final:g} s at rate = {rate:g} Hz is {ticks:.3g} controller ticks; "
                         f"at most {limit:.3g} are allowed: shorten t_final or lower the rate")


def clock(rate: float, t_final: float, dt: float) -> tuple[int, int, int]:
    """Simulator period, controller period and end of the run in microseconds.

    ``ValueError`` (from :func:`check_clock`) for a timing the loop cannot run, and for
    a horizon over :data:`pputils.simulation.MAX_T_FINAL`.
    """
    rate, t_final, dt = checks.positive(rate, "rate"), checks.positive(t_final, "t_final"), checks.positive(dt, "dt")
    if t_final > MAX_T_FINAL:
        raise ValueError(f"t_final = {t_final:g} s is over the limit MAX_T_FINAL = {MAX_T_FINAL:g} s")
    check_clock(rate, dt, t_final)
    return int(round(dt * US)), int(round(US / rate)), int(round(t_final * US))


def _check_bounds(log: TurtleLog, ctl: UnicycleVelocity, strict: bool) -> None:
    if ctl.law.bounds is None:
        return
    coords = _bound_coords(ctl, log.t, log.x, log.y, log.theta)
    first = None
    for name, (lo, hi) in ctl.law.bounds(log.t, ctl.setup.p).items():
        c = np.asarray(coords[name], dtype=float)
        m = np.minimum(c - lo, np.asarray(hi) - c)
        m = np.where(np.isfinite(m), m, -np.inf)
        # once the controller has stopped (goal, or r < r_stop) the polar angles are meaningless:
        # judge the approach only, up to the first stop
        xg, yg, _ = to_goal_frame(log.x, log.y, log.theta, ctl.goal)
        stopped = (log.error() < ctl.goal_tol) | (np.hypot(xg, yg) < ctl.r_stop)
        live = np.cumsum(stopped) == 0
        m_live = np.where(live, m, np.inf)
        i = int(np.argmin(m_live))
        log.margins[name] = float(m_live[i])
        bad = np.flatnonzero(m_live <= 0)
        if bad.size and (first is None or log.t[bad[0]] < first[0]):
            first = (float(log.t[bad[0]]), name)
    log.bound_break = first
    if strict and first is not None:
        raise BoundViolation(f"law {ctl.law.key} at {log.rate:g} Hz: {first[1]} left its bound at "
                             f"t = {first[0]:.3f} s", first[0], first[1], log)
