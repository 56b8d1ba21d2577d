"""A differential-drive robot with the limits of a real one, driven by any law of :mod:`pputils.laws`.

The thesis simulates the ideal unicycle (2.1): any (v, omega) is applied at once and
exactly, the pose is known exactly and without delay. Its future work proposes real robot
models such as the Pioneer. :class:`Robot` adds, each as a parameter that defaults to off:

wheel-speed saturation
    v and omega map to the rim speeds of the two wheels, v_R = v + omega b/2 and
    v_L = v - omega b/2 (b the track); each is limited to ``wheel_speed_max`` (m/s), either
    clipped on its own (``saturation="clip"``, each motor saturates by itself) or both
    scaled by one factor (``"scale"``, the curvature v/omega is kept). ``omega_max`` (rad/s)
    limits the body turn rate first, as a robot's firmware does.
actuator dynamics
    the rim speeds follow the command through a first-order lag of time constant ``tau``
    (s) and/or a rate limit ``accel_max`` (m/s^2 at the rim).
sensor noise
    the controller sees the pose plus Gaussian noise of standard deviation ``noise_xy``
    (m, on x and y) and ``noise_theta`` (rad), drawn from ``numpy.random.default_rng(seed)``.
control delay
    a command reaches the wheels ``delay`` seconds after the pose it was computed from.

:data:`PIONEER_3DX` holds the numbers we take for a Pioneer 3-DX (MobileRobots' published
specification, the Pioneer 3 Operations Manual): wheel diameter 195 mm, top speed 1.2 m/s, top turn
rate 300 deg/s. The track b = 0.33 m (distance between the wheels' contact points) is not
on the specification sheet: it is our estimate from the robot's width, a parameter.

Integration (fixed step ``dt``, default 1 ms)
    *Ideal controller* (every limit off but, possibly, the static saturation, and
    ``control_period=None``): the law is part of the right-hand side and the closed loop
    is integrated by classical Runge-Kutta 4 with step ``dt``; with every limit off this is
    the closed loop of :func:`pputils.simulate` (the tests compare them).
    *Sampled controller* (any of lag, rate limit, noise, delay, or a ``control_period``):
    the controller runs every ``control_period`` (default ``dt``) on the measured pose and
    holds its command (zero-order hold); its own states (the reference generator of a
    chapter-4 law) are integrated by explicit Euler at its rate, as a controller node
    does; the wheel speeds are updated exactly over each step (exponential lag, then the
    rate limit), and the pose is advanced over the step along the exact arc of the
    constant (v, omega). Delay and control period must be whole multiples of ``dt``.

Bounds are judged on the *true* pose, from t = 0 until the controller stops: the
controller stops (commands zero, for good) once its measured goal error
|position| + |heading| drops below ``goal_tol``, or, for a polar law, once the measured r
drops below ``r_stop`` (the polar coordinates (3.1) are undefined at r = 0), as the
turtlesim controller node of chapter 5 does. A non-finite command (the measured pose lies
beyond a barrier) stops the controller too, and the run is marked failed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from .. import checks
from ..families import closed_loop
from ..kinematics import polar, tracking_error, unicycle, wrap
from ..registry import get_law
from ..simulation import Setup, SimulationResult, prepare, sample
from ..verification.batch import POINT_WORK, check_poses, merge

__all__ = ["Robot", "PIONEER_3DX", "IDEAL", "simulate_robot", "simulate_robot_batch", "RobotBatch",
           "wheel_speeds", "saturate", "run_work", "MAX_WORK", "LOOP_WORK"]

#: default fixed integration step (s)
DT = 1e-3
#: the price of one step of the fixed-step loop in pose-steps, i.e. its fixed price (five law calls on small
#: arrays, ~0.5-0.8 ms on 2 loaded cores) over the price of one pose-step (~1-1.3 us); measured with 1
#: and 1,000 poses of (3.16) and (4.23) (closing note of issue 16)
LOOP_WORK = 500
#: work budget of one robot run or batch, steps x (LOOP_WORK + poses). The step is fixed, so the work
#: is known before the run and a run over the budget is refused up front. A task of the limit studies
#: (256 poses over 30 s: 2.27e7) fits; spent, the budget is ~12 s on 2 quiet cores and 22-28 s on 2
#: loaded ones. A chapter-4 law over its default 60 s at dt = 1 ms (3.0e7) does not: it needs
#: t_final <= 47.9 s, or dt = 2 ms.
MAX_WORK = 24_000_000
#: controller steps of noise drawn at once per run when each run has its own seed
NOISE_BLOCK = 256


@dataclass(frozen=True)
class Robot:
    """Limits of a differential-drive robot; every limit defaults to off (the ideal unicycle (2.1)).

    Attributes
    ----------
    wheel_radius : float
        m; only converts rim speeds to wheel angular speeds in the outputs.
    track : float
        Distance b between the two wheels (m).
    wheel_speed_max : float, array or None
        Largest rim speed of each wheel (m/s); None = no saturation. An array (one value
        per run of a batch) is allowed, so one batch can sweep it.
    omega_max : float, array or None
        Largest body turn rate (rad/s); None = none.
    saturation : {"clip", "scale"}
        Clip each wheel on its own, or scale both by the same factor (keeps v/omega).
    tau : float or array
        Time constant of a first-order lag from commanded to actual rim speed (s); 0 = none.
    accel_max : float, array or None
        Largest rim acceleration (m/s^2); None = none.
    noise_xy, noise_theta : float or array
        Standard deviation of the Gaussian noise on the measured x, y (m) and theta (rad).
    delay : float or array
        Time from the pose measurement to the command reaching the wheels (s).
    control_period : float or None
        Sample time of the controller (s); None = continuous when nothing else needs
        sampling, else the integration step.
    seed : int or array of int
        Seed of the noise generator; an array (one seed per run of a batch) gives each run its
        own generator, so that a run's noise does not depend on the batch it is in.
    """

    wheel_radius: float = 0.0975
    track: float = 0.33
    wheel_speed_max: "float | np.ndarray | None" = None
    omega_max: "float | np.ndarray | None" = None
    saturation: str = "clip"
    tau: "float | np.ndarray" = 0.0
    accel_max: "float | np.ndarray | None" = None
    noise_xy: "float | np.ndarray" = 0.0
    noise_theta: "float | np.ndarray" = 0.0
    delay: "float | np.ndarray" = 0.0
    control_period: float | None = None
    seed: "int | np.ndarray" = 0

    def with_(self, **changes) -> "Robot":
        """A copy with some attributes changed (``PIONEER_3DX.with_(delay=0.1)``).

        Parameters
        ----------
        **changes
            Attributes of :class:`Robot` and their new values (an unknown name is a ``ValueError``).

        Returns
        -------
        Robot
            The copy (checked when it is run, by :func:`check_robot`).
        """
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ValueError(f"unknown robot attribute(s) {', '.join(unknown)}; known: "
                             f"{', '.join(f.name for f in fields(self))}")
        return replace(self, **changes)

    @property
    def sampled(self) -> bool:
        """Whether the controller is sampled (see the module docstring); ``ValueError`` for a bad attribute."""
        for name in ("tau", "noise_xy", "noise_theta", "delay"):
            _nonneg(name, getattr(self, name))
        _nonneg("accel_max", self.accel_max, allow_none=True, positive=True)
        return bool(self.control_period is not None or np.any(np.asarray(self.tau) > 0)
                    or self.accel_max is not None or np.any(np.asarray(self.noise_xy) > 0)
                    or np.any(np.asarray(self.noise_theta) > 0) or np.any(np.asarray(self.delay) > 0))


#: the ideal unicycle: every limit off
IDEAL = Robot()
#: a Pioneer 3-DX: 195 mm wheels, 1.2 m/s, 300 deg/s (manufacturer's specification); track 0.33 m (our estimate)
PIONEER_3DX = Robot(wheel_radius=0.0975, track=0.33, wheel_speed_max=1.2, omega_max=math.radians(300.0))


def _nonneg(name: str, value, allow_none: bool = False, positive: bool = False, array: bool = True) -> None:
    """``ValueError`` unless ``value`` is a real number (or, with ``array``, a 1-d array of them) in range.

    ``allow_none``: None means "off", and so may inf (an infinite limit). Booleans, complex
    values, strings and nested lists are refused, as in :mod:`pputils.checks`.
    """
    if value is None:
        if allow_none:
            return
        raise ValueError(f"robot parameter {name} must be a number, got None")
    what = "positive" if positive else "non-negative"
    if checks.is_real(value):
        try:
            arr = np.asarray(float(value))
        except OverflowError:  # an int beyond the float range
            raise ValueError(f"robot parameter {name} = {repr(value)[:20]}... is too large: it must be a {what} "
                             "number") from None
    elif array and isinstance(value, (list, tuple, np.ndarray)):
        try:
            arr = np.asarray(value)
        except ValueError:
            arr = np.asarray(value, dtype=object)
        if arr.ndim != 1 or arr.size == 0 or arr.dtype.kind not in "iuf":
            raise ValueError(f"robot parameter {name} must be a {what} number or a 1-d array of them (one per run "
                             f"of a batch), got {value!r}")
        arr = arr.astype(float)
    else:
        kind = "a number" + (" or a 1-d array of numbers" if array else "")
        raise ValueError(f"robot parameter {name} must be {kind}, got {value!r} ({type(value).__name__})")
    finite = np.all(~np.isnan(arr)) if allow_none else np.all(np.isfinite(arr))  # a limit may be inf (off)
    ok = finite and (np.all(arr > 0) if positive else np.all(arr >= 0))
    if not ok:
        raise ValueError(f"robot parameter {name} = {value!r} must be {what} "
                         f"and {'not NaN' if allow_none else 'finite'}")


#: robot attributes that may be arrays, one value per run of a batch
VECTOR_ATTRS = ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay")


def check_robot(robot: Robot, dt: float, n: int | None = None) -> None:
    """``ValueError`` naming the first bad parameter of ``robot`` (or of the step ``dt``).

    Parameters
    ----------
    robot : Robot
        The robot to check.
    dt : float
        The fixed integration step (s); ``control_period`` and ``delay`` must be whole
        multiples of it.
    n : int, optional
        Number of runs of the batch: an array attribute must have 1 or ``n`` values.
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a pputils.beyond.robot.Robot, got {type(robot).__name__}")
    dt = checks.positive(dt, "dt")
    _nonneg("wheel_radius", robot.wheel_radius, positive=True, array=False)
    _nonneg("track", robot.track, positive=True, array=False)
    _nonneg("wheel_speed_max", robot.wheel_speed_max, allow_none=True, positive=True)
    _nonneg("omega_max", robot.omega_max, allow_none=True, positive=True)
    _nonneg("accel_max", robot.accel_max, allow_none=True, positive=True)
    for name in ("tau", "noise_xy", "noise_theta", "delay"):
        _nonneg(name, getattr(robot, name))
    if n is not None:
        for name in VECTOR_ATTRS:
            size = np.size(getattr(robot, name)) if getattr(robot, name) is not None else 1
            if size not in (1, n):
                raise ValueError(f"robot parameter {name} has {size} values for a batch of {n} runs: give one "
                                 f"value, or one per run")
    if not (isinstance(robot.saturation, str) and robot.saturation in ("clip", "scale")):
        raise ValueError(f"robot parameter saturation must be 'clip' or 'scale', got {robot.saturation!r}")
    if robot.control_period is not None:
        _nonneg("control_period", robot.control_period, positive=True, array=False)
        m = float(robot.control_period) / dt
        if not (m < 2.0 ** 62 and round(m) >= 1 and abs(m - round(m)) <= 1e-6):
            raise ValueError(f"robot parameter control_period = {robot.control_period!r} must be a whole "
                             f"multiple (>= 1) of the step dt = {dt:g}")
    d = np.asarray(robot.delay, dtype=float) / dt
    if not np.all(d < 2.0 ** 62):
        raise ValueError(f"robot parameter delay = {robot.delay!r} is too long for the step dt = {dt:g}")
    if np.any(np.abs(d - np.round(d)) > 1e-6):
        raise ValueError(f"robot parameter delay = {robot.delay!r} must be a whole multiple of the step dt = {dt:g}")
    if np.ndim(robot.seed):
        seeds = np.asarray(robot.seed)
        if seeds.ndim != 1 or seeds.dtype.kind not in "iu" or np.any(seeds < 0) or len(seeds) != (n or len(seeds)):
            raise ValueError(f"robot parameter seed must be a non-negative integer or one per run of the batch, "
                             f"got {robot.seed!r}")
    else:
        checks.count(robot.seed, "robot parameter seed", "seed of the noise generator", zero=True)


def _check_horizon(robot: Robot, t_final: float) -> None:
    """A delay longer than the horizon: the wheels would never get a command (and its buffer may not fit)."""
    if np.any(np.asarray(robot.delay, dtype=float) > t_final):
        raise ValueError(f"robot parameter delay = {robot.delay!r} is longer than the horizon t_final = "
                         f"{t_final:g} s: no command would reach the wheels")


# ----------------------------------------------------------------------------- wheels

def wheel_speeds(v, omega, track: float):
    """Rim speeds (v_R, v_L) = (v + omega b/2, v - omega b/2) of a differential drive."""
    return v + 0.5 * track * omega, v - 0.5 * track * omega


def saturate(robot: Robot, v, omega):
    """The (v, omega) the wheels can give for a commanded (v, omega) (``omega_max``, then the wheel limit)."""
    if robot.omega_max is not None:
        omega = np.clip(omega, -np.asarray(robot.omega_max), robot.omega_max)
    if robot.wheel_speed_max is None:
        return v, omega
    s = robot.wheel_speed_max
    vr, vl = wheel_speeds(v, omega, robot.track)
    if robot.saturation == "clip":
        vr, vl = np.clip(vr, -s, s), np.clip(vl, -s, s)
    else:
        f = np.maximum(1.0, np.maximum(np.abs(vr), np.abs(vl)) / s)
        vr, vl = vr / f, vl / f
    return 0.5 * (vr + vl), (vr - vl) / robot.track


# ----------------------------------------------------------------------------- batch core

@dataclass
class RobotBatch:
    """Per-run summary of :func:`simulate_robot_batch` (N runs; arrays of shape (N,)).

    Attributes
    ----------
    margin : dict of ndarray
        Smallest distance of each bounded coordinate to its bounds while the controller ran.
    rel_margin : ndarray
        Smallest margin over all bounded coordinates, divided by the half width of the bound
        at that instant: 1 at the centre, 0 on a bound, negative outside. NaN for an unbounded law.
    crossed : ndarray of bool
        A bound was crossed (margin <= 0) at some step.
    t_cross : ndarray
        Time of the first crossing (NaN if none).
    time_to_goal : ndarray
        Time the controller declared the goal (NaN if it did not by t_final).
    failed : ndarray of bool
        The law gave a non-finite command (the measured pose was beyond a barrier).
    peak_demand : ndarray
        Largest rim speed the law asked for, max |v +- omega b/2| before saturation (m/s).
    final_error : ndarray
        |position error| + |heading error| at the end.
    """

    law: str
    reference: str | None
    margin: dict
    rel_margin: np.ndarray
    crossed: np.ndarray
    t_cross: np.ndarray
    time_to_goal: np.ndarray
    failed: np.ndarray
    peak_demand: np.ndarray
    final_error: np.ndarray
    extra: dict = field(default_factory=dict)

    def as_columns(self) -> dict:
        """Flat dict of per-run columns (for a table or a Parquet file)."""
        out = {"rel_margin": self.rel_margin, "crossed": self.crossed, "t_cross": self.t_cross,
               "time_to_goal": self.time_to_goal, "failed": self.failed, "peak_demand": self.peak_demand,
               "final_error": self.final_error}
        for k, m in self.margin.items():
            out[f"margin_{k}"] = m
        return out


def _col(value, n: int, default: float = 0.0) -> np.ndarray:
    if value is None:
        return np.full(n, default)
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,))
    return arr.copy()


class _Loop:
    """The fixed-step closed loop of N runs side by side (see the module docstring)."""

    def __init__(self, s: Setup, robot: Robot, dt: float, goal_tol: float, r_stop: float, record_every: int = 0):
        self.s, self.robot, self.dt = s, robot, float(dt)
        self.n = s.y0.shape[1]
        self.naux = s.y0.shape[0] - 3
        self.goal_tol, self.r_stop = float(goal_tol), (float(r_stop) if s.law.family == "polar" else 0.0)
        self.record_every = record_every
        n = self.n
        self.sat_max = None if robot.wheel_speed_max is None else _col(robot.wheel_speed_max, n)
        om = None if robot.omega_max is None else _col(robot.omega_max, n)
        self._rb = replace(robot, wheel_speed_max=self.sat_max, omega_max=om)
        self.tau = _col(robot.tau, n)
        self.acc = None if robot.accel_max is None else _col(robot.accel_max, n)
        self.nxy, self.nth = _col(robot.noise_xy, n), _col(robot.noise_theta, n)
        self.dsteps = np.round(_col(robot.delay, n) / dt).astype(int)
        if np.ndim(robot.seed):  # one generator per run, drawn NOISE_BLOCK controller steps at a time
            self.rng, self.rngs, self.block = None, [np.random.default_rng(int(v)) for v in robot.seed], None
        else:
            self.rng = np.random.default_rng(robot.seed)

    def _noise(self, n: int) -> np.ndarray:
        """Standard normal noise (3, n) of one controller step."""
        if self.rng is not None:
            return self.rng.standard_normal((3, n))
        if self.block is None or self.used == NOISE_BLOCK:
            self.block = np.stack([g.standard_normal((NOISE_BLOCK, 3)) for g in self.rngs], axis=-1)
            self.used = 0
        self.used += 1
        return self.block[self.used - 1]

    # -- pieces
    def _law(self, t: float, y: np.ndarray):
        with np.errstate(all="ignore"):
            return closed_loop(self.s, t, y)

    def _coords(self, pose, aux):
        """The law's bounded coordinates at the true pose (and the controller's reference state)."""
        with np.errstate(all="ignore"):
            if self.s.law.family == "polar":
                r, g, d = polar(pose[0], pose[1], pose[2])
                return {"r": r, "gamma": g, "delta": d}
            e1, e2, e3 = tracking_error(pose[0], pose[1], pose[2], aux[0])
            return {"e1": e1, "e2": e2, "e3": e3}

    def _sat(self, v, w):
        return saturate(self._rb, v, w)

    def _margins(self, t: float, coords: dict):
        s = self.s
        if s.law.bounds is None:
            return {}, np.full(self.n, np.nan)
        out, rel = {}, np.full(self.n, np.inf)
        for name, (lo, hi) in s.law.bounds(t, s.p).items():
            c = np.asarray(coords[name], dtype=float)
            m = np.minimum(c - lo, hi - c)
            m = np.where(np.isfinite(m), m, -np.inf)
            out[name] = m
            rel = np.minimum(rel, m / (0.5 * (np.asarray(hi) - np.asarray(lo))))
        return out, rel

    def _goal_err(self, y):
        err = np.hypot(y[0], y[1])
        return err + np.abs(wrap(y[2])) if self.s.law.regulates_heading else err

    # -- run
    def run(self, t_final: float):
        s, dt, n, robot = self.s, self.dt, self.n, self.robot
        steps = int(round(t_final / dt))
        sampled = robot.sampled
        m_ctl = 1 if robot.control_period is None else int(round(robot.control_period / dt))
        b = robot.track
        y = s.y0.astype(float).copy()          # true pose in the goal frame (+ aux in ideal mode)
        aux = y[3:].copy()                      # the controller's own states (sampled mode)
        stopped = np.zeros(n, bool)
        failed = np.zeros(n, bool)
        ttg = np.full(n, np.nan)
        t_cross = np.full(n, np.nan)
        names = list(s.law.bounds(0.0, s.p)) if s.law.bounds is not None else []
        margin = {k: np.full(n, np.inf) for k in names}
        rel = np.full(n, np.inf if names else np.nan)
        peak = np.zeros(n)
        cmd = np.zeros((2, n))                  # held command (rim speeds R, L) after the controller
        wheels = np.zeros((2, n))               # actual rim speeds
        L = int(self.dsteps.max()) + 1
        buf = np.zeros((L, 2, n))               # ring buffer of held commands, for the delay
        cols = np.arange(n)
        rec = {"t": [], "Y": [], "v": [], "w": [], "vc": [], "wc": [], "meas": []}
        v_app = np.zeros(n); w_app = np.zeros(n); v_cmd = np.zeros(n); w_cmd = np.zeros(n)
        meas = y[:3].copy()

        def judge(k, yy):
            t = k * dt
            coords = self._coords(yy[:3], aux if sampled else yy[3:])
            ms, rl = self._margins(t, coords)
            live = ~stopped
            for name, mm in ms.items():
                margin[name] = np.where(live, np.minimum(margin[name], mm), margin[name])
            if names:
                rel[:] = np.where(live, np.minimum(rel, rl), rel)
                hit = live & (rl <= 0) & np.isnan(t_cross)
                t_cross[hit] = t

        def record(k):
            rec["t"].append(k * dt)
            rec["Y"].append(np.vstack([y[:3], aux]) if sampled else y.copy())
            rec["v"].append(v_app.copy()); rec["w"].append(w_app.copy())
            rec["vc"].append(v_cmd.copy()); rec["wc"].append(w_cmd.copy())
            rec["meas"].append(meas.copy() if sampled else y[:3].copy())

        def controller_stops(k, yy):
            """Latch the stop of runs at the goal (measured error) or at r < r_stop."""
            err = self._goal_err(yy)
            new = ~stopped & ((err < self.goal_tol) | (np.hypot(yy[0], yy[1]) < self.r_stop))
            ttg[new & (err < self.goal_tol)] = k * dt
            stopped[new] = True

        for k in range(steps + 1):
            t = k * dt
            if not sampled:
                controller_stops(k, y)
                v, w, rates, _ = self._law(t, y)
                v = np.broadcast_to(v, (n,)); w = np.broadcast_to(w, (n,))
                vr, vl = wheel_speeds(v, w, b)
                dem = np.maximum(np.abs(vr), np.abs(vl))
                peak = np.where(~stopped & np.isfinite(dem), np.maximum(peak, dem), peak)
                v_cmd, w_cmd = np.where(stopped, 0.0, v), np.where(stopped, 0.0, w)
                v_app, w_app = self._sat(v_cmd, w_cmd)
                judge(k, y)
                if self.record_every and k % self.record_every == 0:
                    record(k)
                if k == steps:
                    break
                ynew = self._rk4(t, y, stopped)
                bad = ~np.all(np.isfinite(ynew), axis=0) & ~stopped
                failed |= bad
                stopped |= bad
                y = np.where(stopped[None, :], y, ynew)
                continue
            # sampled controller
            if k % m_ctl == 0:
                noise = self._noise(n)
                meas = y[:3] + noise * np.vstack([self.nxy, self.nxy, self.nth])
                meas[2] = wrap(meas[2])
                controller_stops(k, meas)
                v, w, rates, _ = self._law(t, np.vstack([meas, aux]))
                v = np.broadcast_to(np.asarray(v, float), (n,)); w = np.broadcast_to(np.asarray(w, float), (n,))
                bad = ~(np.isfinite(v) & np.isfinite(w)) & ~stopped
                failed |= bad
                stopped |= bad
                vr, vl = wheel_speeds(v, w, b)
                dem = np.maximum(np.abs(vr), np.abs(vl))
                peak = np.where(~stopped, np.maximum(peak, dem), peak)
                v_cmd, w_cmd = np.where(stopped, 0.0, v), np.where(stopped, 0.0, w)
                vs, ws = self._sat(v_cmd, w_cmd)
                cmd = np.vstack(wheel_speeds(vs, ws, b))
                if self.naux:
                    r = np.vstack([np.broadcast_to(np.asarray(a, float), (n,)) for a in rates])
                    aux = np.where(stopped[None, :], aux, aux + m_ctl * dt * r)
            buf[k % L] = cmd
            applied = np.where(k - self.dsteps >= 0, buf[(k - self.dsteps) % L, :, cols].T, 0.0)
            # actuator: exponential lag, then the rate limit
            target = applied
            lagged = np.where(self.tau > 0, target + (wheels - target) * np.exp(-dt / np.where(self.tau > 0, self.tau, 1.0)),
                              target)
            if self.acc is not None:
                lagged = wheels + np.clip(lagged - wheels, -self.acc * dt, self.acc * dt)
            wheels = lagged
            v_app = 0.5 * (wheels[0] + wheels[1])
            w_app = (wheels[0] - wheels[1]) / b
            judge(k, y)
            if self.record_every and k % self.record_every == 0:
                record(k)
            if k == steps:
                break
            # exact arc of constant (v, omega) over dt
            th = y[2]
            half = 0.5 * w_app * dt
            sinc = np.where(np.abs(half) > 1e-12, np.sin(half) / np.where(half == 0, 1.0, half), 1.0)
            y = y.copy()
            y[0] = y[0] + v_app * dt * sinc * np.cos(th + half)
            y[1] = y[1] + v_app * dt * sinc * np.sin(th + half)
            y[2] = th + w_app * dt
        final = self._goal_err(y)
        crossed = ~np.isnan(t_cross)
        out = RobotBatch(s.law.key, s.reference, {k: v for k, v in margin.items()}, rel, crossed, t_cross, ttg,
                         failed, peak, final)
        return out, rec, y

    def _rk4(self, t, y, stopped):
        dt = self.dt

        def f(tt, yy):
            v, w, rates, _ = self._law(tt, yy)
            v, w = self._sat(np.where(stopped, 0.0, v), np.where(stopped, 0.0, w))
            out = np.empty_like(yy)
            out[0], out[1], out[2] = unicycle(yy[2], v, w)
            for i, a in enumerate(rates):
                out[3 + i] = np.where(stopped, 0.0, a)
            return out
        k1 = f(t, y)
        k2 = f(t + 0.5 * dt, y + 0.5 * dt * k1)
        k3 = f(t + 0.5 * dt, y + 0.5 * dt * k2)
        k4 = f(t + dt, y + dt * k3)
        return y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def run_work(t_final: float, dt: float, n: int) -> int:
    """Work of a robot run of ``n`` poses over ``t_final`` s at the step ``dt``, in pose-steps.

    Parameters
    ----------
    t_final, dt : float
        Horizon and fixed step (s).
    n : int
        Number of poses run side by side.

    Returns
    -------
    int
        ``steps * (LOOP_WORK + n)`` with ``steps = round(t_final / dt)``: what the budget
        ``max_work`` of :func:`simulate_robot_batch` is compared with (an upper bound: the
        loop ends early once every controller has stopped).
    """
    steps = checks.positive(t_final, "t_final") / checks.positive(dt, "dt")
    if not steps < 2.0 ** 62:  # a step of 1e-300 s: no loop could run it anyway
        raise ValueError(f"t_final = {t_final:g} s at dt = {dt:g} s is over 2**62 steps")
    return int(round(steps)) * (LOOP_WORK + int(n))


def check_work(t_final: float, dt: float, n: int, max_work, price: int = 1) -> None:
    """``ValueError`` before the run when its work would be over ``max_work`` (see :data:`MAX_WORK`).

    ``price``: pose-steps one pose-step costs (:data:`pputils.verification.batch.POINT_WORK` for a custom law
    called once per point).
    """
    checks.count(max_work, "max_work", "pose-steps")
    if not t_final / dt < 2.0 ** 62 or run_work(t_final, dt, price * n) > max_work:
        steps = t_final / dt
        work = steps * (LOOP_WORK + price * n)
        fit = max_work // (LOOP_WORK + price * n)
        slow = (f"; its law is called once per point (it refuses arrays), so each pose-step counts {price}: "
                "written with numpy instead of math it runs that much faster" if price > 1 else "")
        raise ValueError(
            f"t_final = {t_final:g} s at dt = {dt:g} s is {steps:.6g} steps of {n} pose(s): {work:.3g} pose-steps of work, "
            f"over the robot model's budget max_work = {max_work} (steps x ({LOOP_WORK} + poses), ~12 s on 2 quiet "
            f"cores){slow}: at most {fit} steps fit, e.g. t_final <= {fit * dt:.4g} s; raise dt, shorten t_final, "
            "split the batch, or raise max_work")


def _price(s: Setup) -> int:
    """:data:`pputils.verification.batch.POINT_WORK` for a custom law that refuses arrays (found by one evaluation), else 1."""
    per_point = getattr(s.law.control, "per_point", None)
    if per_point is None:
        return 1
    with np.errstate(all="ignore"):
        closed_loop(s, 0.0, s.y0)  # a bug in the law is reported here as it would be at the first step
    return POINT_WORK if per_point() else 1


def _run_args(law, goal, t_final, params: dict):
    """The checks of :func:`pputils.simulate` on the goal, the horizon and the law parameters."""
    goal = checks.pose(goal, "goal")
    t_final = checks.optional_positive(t_final, "t_final")
    return goal, t_final, checks.params(params, f"(law {law.key})")


def _check_common(law, goal_tol, r_stop):
    law = get_law(law)
    if law.family == "dfl":
        raise ValueError(f"law {law.key}: the robot model takes the polar (ch. 3) and time-varying (ch. 4) laws; "
                         "the DFL laws (2.17)-(2.19) command an acceleration, not (v, omega)")
    checks.nonnegative(goal_tol, "goal_tol")
    checks.nonnegative(r_stop, "r_stop")
    return law


def simulate_robot_batch(law, q0s, robot: Robot = IDEAL, t_final: float | None = None, goal=(0.0, 0.0, 0.0),
                         reference: str | None = None, *, dt: float = DT, goal_tol: float = 1e-3,
                         r_stop: float = 1e-3, max_work: int = MAX_WORK, **params) -> RobotBatch:
    """Run ``law`` on ``robot`` from each pose of ``q0s`` (shape (N, 3)); per-run summaries.

    The robot's limits may be arrays of shape (N,) (one value per run), so a batch can
    sweep a limit. Parameters as :func:`simulate_robot`; ``max_work`` is the work budget
    in pose-steps (:data:`MAX_WORK`, compared with :func:`run_work` before the run).

    Raises
    ------
    ValueError
        A bad robot parameter or argument (named), a pose :func:`pputils.simulate` would
        reject (``q0s[i] = ...: <reason>``), or a run whose work is over ``max_work``.
    """
    law = _check_common(law, goal_tol, r_stop)
    q0s = check_poses(q0s, "q0s")
    check_robot(robot, dt, len(q0s))
    goal, t_final, params = _run_args(law, goal, t_final, params)
    setups = []
    for i, q0 in enumerate(q0s):
        try:
            setups.append(prepare(law, q0, goal, reference, t_final, **params))
        except ValueError as exc:
            raise ValueError(f"q0s[{i}] = {tuple(float(v) for v in q0)}: {exc}") from None
    s = merge(setups)
    _check_horizon(robot, s.t_final)
    check_work(s.t_final, dt, len(setups), max_work, _price(s))
    loop = _Loop(s, robot, dt, goal_tol, r_stop)
    out, _, _ = loop.run(s.t_final)
    out.extra.update({"dt": dt, "goal_tol": goal_tol, "r_stop": r_stop, "sampled": robot.sampled})
    return out


class _Sol:
    """What :func:`pputils.simulation.sample` reads of a run (``t_end``, ``y_end``,
    ``samples(t)``), over the recorded fixed-step samples (linear interpolation)."""

    def __init__(self, t: np.ndarray, Y: np.ndarray):
        self.t, self.ts, self._Y = t, t, Y
        self.t_end, self.y_end, self.nfev = float(t[-1]), Y[:, -1].copy(), 0

    def samples(self, tt: np.ndarray) -> np.ndarray:
        return np.vstack([np.interp(tt, self.t, row) for row in self._Y])


def simulate_robot(law, q0, robot: Robot = IDEAL, t_final: float | None = None, goal=(0.0, 0.0, 0.0),
                   reference: str | None = None, *, dt: float = DT, out_dt: float = 0.01,
                   goal_tol: float = 1e-3, r_stop: float = 1e-3, max_work: int = MAX_WORK,
                   **params) -> SimulationResult:
    """Simulate ``law`` on ``robot`` from ``q0``: a :class:`~pputils.SimulationResult`.

    Parameters
    ----------
    law, q0, t_final, goal, reference, **params
        As :func:`pputils.simulate`.
    robot : Robot
        The limits (default: none, the ideal unicycle).
    dt : float
        Fixed integration step (s), default 1 ms.
    out_dt : float
        Output sampling (a whole multiple of dt), default 0.01 s as :func:`pputils.simulate`.
    goal_tol, r_stop : float
        The controller stops once the measured goal error < goal_tol, or (polar laws) the
        measured r < r_stop (see the module docstring).
    max_work : int
        Work budget in pose-steps (default :data:`MAX_WORK`): a run whose :func:`run_work`
        is larger is refused before it starts.

    Returns
    -------
    SimulationResult
        ``x, y, theta`` the true pose; ``v, omega`` the speeds the wheels gave; ``coords``
        and ``bounds`` from the true pose (and the controller's reference states);
        ``status`` "goal" if the controller declared the goal, "failed" after a
        non-finite command, else "t_final". ``extra`` holds the commanded speeds
        (``v_cmd``, ``omega_cmd``), the measured pose (``measured``), the per-run summary
        (``summary``: a :class:`RobotBatch` of one run) and the settings.

    Raises
    ------
    ValueError
        Bad robot parameter (named), anything :func:`pputils.simulate` rejects, or a run
        whose work is over ``max_work``.
    """
    law = _check_common(law, goal_tol, r_stop)
    check_robot(robot, dt)
    ratio = checks.positive(out_dt, "out_dt") / dt
    if not (ratio < 2.0 ** 62 and round(ratio) >= 1 and abs(ratio - round(ratio)) < 1e-6):
        raise ValueError(f"out_dt = {out_dt!r} must be a positive whole multiple (>= 1) of dt = {dt:g}")
    q0 = checks.pose(q0, "q0")
    goal, t_final, params = _run_args(law, goal, t_final, params)
    for name in ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay"):
        if np.ndim(getattr(robot, name)) > 0:
            raise ValueError(f"robot parameter {name} must be one number for one run (arrays: simulate_robot_batch)")
    s1 = prepare(law, q0, goal, reference, t_final, **params)
    _check_horizon(robot, s1.t_final)
    s = Setup(s1.law, s1.reference, s1.p, s1.goal, s1.q0, s1.y0[:, None], s1.t_final)
    check_work(s1.t_final, dt, 1, max_work, _price(s))
    loop = _Loop(s, robot, dt, goal_tol, r_stop, record_every=int(round(ratio)))
    summary, rec, _ = loop.run(s.t_final)
    t = np.array(rec["t"])
    Y = np.stack(rec["Y"], axis=1)[:, :, 0]
    status = "failed" if summary.failed[0] else ("goal" if np.isfinite(summary.time_to_goal[0]) else "t_final")
    message = {"failed": "the law gave a non-finite command; the controller stopped",
               "goal": f"the controller declared the goal at t = {summary.time_to_goal[0]:.6g} s",
               "t_final": f"reached t_final = {s.t_final:g} s"}[status]
    with np.errstate(all="ignore"):
        res, t_bad = sample(s1, _Sol(t, Y), out_dt, status, message)
    n = res.t.size   # the record ends before a sample whose law quantities are not finite
    if t_bad is not None:
        res.message += (f"; from t = {t_bad:.6g} s the law's coordinates or V are not finite (e.g. the "
                        "parked robot left a bound that kept shrinking after the controller stopped): "
                        "the record ends there")
    res.v = np.array(rec["v"])[:n, 0]
    res.omega = np.array(rec["w"])[:n, 0]
    res.extra.update({"v_cmd": np.array(rec["vc"])[:n, 0], "omega_cmd": np.array(rec["wc"])[:n, 0],
                      "measured": np.array(rec["meas"])[:n, :, 0].T, "summary": summary, "robot": robot,
                      "dt": dt, "sampled": robot.sampled, "goal_tol": goal_tol, "r_stop": r_stop})
    return res
