"""The chapter-4 (time-varying) laws in the turtlesim loop, with the reference integrated by the controller node.

The thesis ran only its polar laws in ROS and proposed the time-varying ones as future
work. A chapter-4 law needs its reference x_d(t) (the heating function (4.4) or the
damped oscillator (4.8)-(4.9)): in ROS it lives inside the controller node, which
integrates it between its timer ticks. :class:`ReferenceController` does that on the
public pieces of :mod:`pputils.ros.turtlesim` (its :class:`~pputils.ros.turtlesim.TurtleSim`,
messages and :class:`~pputils.ros.turtlesim.UnicycleVelocity`), and :func:`run_tv` is the
discrete-event loop of the two nodes.

Integration of the reference between ticks (``integrator``):

``"rk4"`` (default)
    one classical Runge-Kutta step over the tick interval, with the robot's pose held at
    the last measured one (the node knows nothing newer). The heating function depends on
    the lateral error e2, which is recomputed from the held pose and the moving x_d.
``"euler"``
    one explicit Euler step from the last tick, as :class:`~pputils.ros.turtlesim.UnicycleVelocity` does.

The controller uses its own clock t (the tick time) in rho(t) and in the heating
function's sin t. It stops (publishes zero) once |position error| + |heading error| is
below ``goal_tol``. The bound on e3 is judged after every simulator step (62.5 Hz) on the
turtle's pose, from t = 0 to the controller's stop; e3 = theta_d - theta does not depend
on the reference, e1 and e2 are computed with the reference the node holds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..families import closed_loop
from ..kinematics import to_goal_frame, tracking_error, wrap
from ..registry import get_law
from . import turtlesim
from .turtlesim import DT, US, TurtleSim, UnicycleVelocity, Velocity, clock, command_of

__all__ = ["ReferenceController", "run_tv", "TVLog", "START", "GOAL", "break_rate"]

#: goal of the chapter-5 runs, and a start 1 m behind and 1 m to the right of it: the thesis'
#: chapter-4 initial pose (-1, -1, 0) relative to the goal (our choice; the thesis ran no such case)
GOAL = (9.0, 9.0, 0.0)
START = (8.0, 8.0, 0.0)


class ReferenceController(UnicycleVelocity):
    """Controller node of a chapter-4 law that integrates its reference generator between ticks.

    Parameters
    ----------
    law : str
        A chapter-4 key (``4.2``, ``4.13``, ``4.17``, ``4.20``, ``4.23``).
    start, goal, reference, goal_tol, **params
        As :class:`pputils.ros.turtlesim.UnicycleVelocity`.
    integrator : {"rk4", "euler"}
        How the reference is advanced between ticks (see the module docstring).
    """

    def __init__(self, law: str, start=START, goal=GOAL, reference: str | None = "heating", goal_tol: float = 1e-3,
                 integrator: str = "rk4", **params):
        if get_law(law).family != "tv":  # before the parent's checks, which would blame the reference
            raise ValueError(f"law {get_law(law).key} is not a time-varying (chapter 4) law; "
                             "run it with pputils.ros.turtlesim.run")
        super().__init__(law, start, goal, reference, goal_tol, 0.0, **params)
        if integrator not in ("rk4", "euler"):
            raise ValueError(f"integrator must be 'rk4' or 'euler', got {integrator!r}")
        self.integrator = integrator
        self.held: np.ndarray | None = None   # pose (goal frame) measured at the last tick
        self.stopped_at: float | None = None
        self.ticks: list = []                 # (t, xd, ...aux) after each tick

    def _rates(self, t: float, pose3: np.ndarray, aux: np.ndarray) -> np.ndarray:
        return np.asarray(closed_loop(self.setup, t, np.concatenate([pose3, aux]))[2], dtype=float)

    def advance(self, t: float) -> None:
        """Integrate the reference from the last tick to ``t`` (pose held at the last measurement)."""
        if self.t_last is None or self.held is None or t <= self.t_last:
            return
        h, t0, a = t - self.t_last, self.t_last, self.aux
        if self.integrator == "euler":
            self.aux = a + h * self._rates(t0, self.held, a)
            return
        k1 = self._rates(t0, self.held, a)
        k2 = self._rates(t0 + h / 2, self.held, a + h / 2 * k1)
        k3 = self._rates(t0 + h / 2, self.held, a + h / 2 * k2)
        k4 = self._rates(t0 + h, self.held, a + h * k3)
        self.aux = a + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def calculate(self, pose, t: float) -> tuple[float, float]:
        """(v, omega) at ``pose`` and controller time ``t``; (0, 0) once the goal is reached."""
        if self.stopped_at is None:
            self.advance(t)
        self.t_last = t
        y = self._state(pose)
        self.held = y[:3].copy()
        self.ticks.append((t, *self.aux.tolist()))
        if self.stopped_at is not None or self.is_goal_reached(pose):
            if self.stopped_at is None:
                self.stopped_at = t
            return 0.0, 0.0
        with np.errstate(all="ignore"):
            v, w, _, coords = closed_loop(self.setup, t, y)
        self.coords = {k: float(c) for k, c in coords.items()}
        if not (math.isfinite(v) and math.isfinite(w)):
            raise FloatingPointError(f"law {self.law.key} gives a non-finite input at t = {t:.3f} s")
        return float(v), float(w)


@dataclass
class TVLog:
    """What :func:`run_tv` recorded, sampled after every simulator step (t = k dt)."""

    law: str
    reference: str
    rate: float
    integrator: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    xd: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    e3: np.ndarray
    bound: np.ndarray            # upper bound on |e3| at each sample (inf for an unbounded law)
    margin: float                # smallest (bound - |e3|) while the controller ran
    bound_break: float | None    # first time e3 was outside its bound (None if never)
    stopped_at: float | None     # time the controller declared the goal
    failed_at: float | None      # time the law gave a non-finite input (then the node publishes zero)
    params: dict = field(default_factory=dict)
    goal: tuple = GOAL
    q0: tuple = START

    @property
    def rel_margin(self) -> float:
        """Smallest (bound - |e3|)/bound while the controller ran (1 = e3 = 0, <= 0 = bound crossed)."""
        live = self._live()
        with np.errstate(all="ignore"):
            r = (self.bound - np.abs(self.e3)) / self.bound
        return float(np.min(np.where(live, r, np.inf)))

    def _live(self) -> np.ndarray:
        return self.t <= (self.stopped_at if self.stopped_at is not None else np.inf)


def run_tv(law: str, reference: str = "heating", rate: float = 62.5, t_final: float | None = None,
           start=START, goal=GOAL, integrator: str = "rk4", dt: float = DT, goal_tol: float = 1e-3,
           **params) -> TVLog:
    """Run turtlesim and the reference-integrating controller node for ``t_final`` seconds.

    Parameters
    ----------
    law, reference : str
        A chapter-4 law and its generator.
    rate : float
        Controller rate (Hz); turtlesim steps at 1/dt = 62.5 Hz whatever the rate.
    t_final : float, optional
        Simulated time; default the law's (as :func:`pputils.simulate`).
    start, goal : (x, y, theta)
        In the window frame; default :data:`START`, :data:`GOAL`.
    integrator : {"rk4", "euler"}
        Reference integration between ticks.
    **params
        Law parameters (defaults: the thesis settings of chapter 4).
    """
    rate = checks.positive(rate, "rate")
    t_final = checks.optional_positive(t_final, "t_final")
    ctl = ReferenceController(law, start, goal, reference, goal_tol, integrator, **params)
    if t_final is None:
        t_final = ctl.setup.t_final
    us = US
    # the replica's clock checks: a period that rounds to 0 us, a horizon over MAX_T_FINAL or an
    # event loop over turtlesim.EVENT_LOOP_MAX steps or ticks is a ValueError here, before any memory
    sim_period, ctl_period, end = clock(rate, t_final, dt)
    sim = TurtleSim(start, dt=dt)
    n = end // sim_period
    rec = np.zeros((8, n + 1))
    naux = ctl.aux.size
    last_pose = sim.pose
    rec[:, 0] = (0.0, sim.x, sim.y, sim.theta, 0.0, 0.0, ctl.aux[0], 0.0)
    next_sim, next_ctl, k = sim_period, 0, 0
    failed_at = None
    while True:
        if next_ctl < next_sim and next_ctl <= end:  # a controller tick strictly before the next step
            tc = next_ctl / us
            v = w = 0.0
            if failed_at is None:
                try:
                    v, w = ctl.calculate(last_pose, tc)
                except FloatingPointError:
                    failed_at = tc
            sim.command(Velocity(v, w), tc)
            next_ctl += ctl_period
            continue
        if next_sim > end:
            break
        sim.t = (next_sim - sim_period) / us
        pose = sim.step()
        sim.t = next_sim / us
        k += 1
        # the reference the node holds at this instant (integrated from its last tick, pose held)
        rec[:, k] = (sim.t, pose.x, pose.y, pose.theta, *command_of(Velocity(pose.linear_velocity,
                                                                              pose.angular_velocity)),
                     ctl.aux[0], 0.0)
        last_pose = pose
        next_sim += sim_period
    t, x, y, th, v, w, xd = rec[0, :k + 1], rec[1, :k + 1], rec[2, :k + 1], rec[3, :k + 1], rec[4, :k + 1], \
        rec[5, :k + 1], rec[6, :k + 1]
    xg, yg, thg = to_goal_frame(x, y, th, ctl.goal)
    e1, e2, e3 = tracking_error(xg, yg, wrap(thg), xd)
    if ctl.law.bounds is not None:
        lo, hi = ctl.law.bounds(t, ctl.setup.p)["e3"]
        bound = np.broadcast_to(np.asarray(hi, dtype=float), t.shape).copy()
    else:
        bound = np.full(t.shape, np.inf)
    live = t <= (ctl.stopped_at if ctl.stopped_at is not None else np.inf)
    m = np.where(live, bound - np.abs(e3), np.inf)
    bad = np.flatnonzero(m <= 0)
    del naux
    return TVLog(ctl.law.key, ctl.setup.reference, float(rate), integrator, t, x, y, th, v, w, xd, e1, e2, e3, bound,
                 float(np.min(m)), float(t[bad[0]]) if bad.size else None, ctl.stopped_at, failed_at,
                 params={k_: float(v_) for k_, v_ in ctl.setup.p.items()}, goal=tuple(goal), q0=tuple(start))


def break_rate(law: str, reference: str, rates, **kw) -> dict:
    """Run :func:`run_tv` at each rate (from fast to slow); the fastest rate at which the e3 bound breaks.

    Returns ``{"rates", "rel_margin", "broke", "failed", "break_rate", "holds_above"}``:
    ``break_rate`` is the fastest rate whose run crossed the bound or failed (None if none
    did); ``holds_above`` the slowest rate such that every faster tested rate kept it.

    Parameters
    ----------
    law, reference : str
        A chapter-4 law and its generator.
    rates : sequence of float
        1 to :data:`MAX_RATES` controller rates (Hz), each > 0 (each run is bounded by the
        replica's event-loop limit, so the list bounds the work).
    **kw
        Passed to :func:`run_tv`.
    """
    if isinstance(rates, (str, bytes)) or not hasattr(rates, "__len__") or not 0 < len(rates) <= MAX_RATES:
        raise ValueError(f"rates must be a list of 1 to {MAX_RATES} controller rates (Hz), got {rates!r}")
    rates = sorted((checks.positive(r, f"rates[{i}]") for i, r in enumerate(rates)), reverse=True)
    out = {"rates": rates, "rel_margin": [], "broke": [], "failed": []}
    for r in rates:
        log = run_tv(law, reference, r, **kw)
        out["rel_margin"].append(log.rel_margin)
        out["broke"].append(log.bound_break is not None or log.failed_at is not None)
        out["failed"].append(log.failed_at is not None)
    broke = [r for r, b in zip(rates, out["broke"]) if b]
    out["break_rate"] = broke[0] if broke else None
    holds = None
    for r, b in zip(rates, out["broke"]):
        if b:
            break
        holds = r
    out["holds_above"] = holds
    return out


#: most rates one :func:`break_rate` call runs (twice the study's :data:`RATES`)
MAX_RATES = 30
#: controller rates of the study (Hz), from turtlesim's own 62.5 Hz down to 1 Hz
RATES = (62.5, 50.0, 40.0, 31.25, 25.0, 20.0, 15.0, 12.5, 10.0, 7.5, 5.0, 4.0, 3.0, 2.0, 1.0)
#: the chapter-4 laws with a bound on e3
BOUNDED = (("4.17", "heating"), ("4.17", "oscillator"), ("4.20", "heating"), ("4.20", "oscillator"),
           ("4.23", "heating"), ("4.23", "oscillator"))


def continuous_gap(law: str, reference: str, rate: float = 62.5, **kw) -> dict:
    """The turtlesim run against :func:`pputils.simulate` from the same relative pose.

    Returns the largest |e3_ROS - e3_continuous| and the relative margins of both
    (smallest (bound - |e3|)/bound over the run).
    """
    from ..simulation import simulate
    entry = get_law(law)
    if entry.bounds is None:
        raise ValueError(f"law {entry.key} has no bound on e3: continuous_gap compares the margins of the "
                         f"bounded laws ({', '.join(sorted({k for k, _ in BOUNDED}))})")
    log = run_tv(law, reference, rate, **kw)
    q0 = tuple(float(s - g) for s, g in zip(kw.get("start", START), kw.get("goal", GOAL)))
    res = simulate(law, q0, t_final=float(log.t[-1]), reference=reference)
    e3c = np.interp(log.t, res.t, res.e3)
    hi = res.bounds["e3"][1]
    return {"max_abs_de3": float(np.max(np.abs(e3c - log.e3))), "rel_margin_ros": log.rel_margin,
            "rel_margin_continuous": float(np.min((hi - np.abs(res.e3)) / hi))}


def study(rates=RATES, cases=BOUNDED, integrators=("rk4", "euler")) -> dict:
    """The rate study of the part "Beyond the thesis" (``scripts/ros_tv.py`` stores it as JSON)."""
    out = {"rates": list(rates), "start": list(START), "goal": list(GOAL), "dt": DT, "cases": []}
    for law, ref in cases:
        entry = {"law": law, "reference": ref, **continuous_gap(law, ref)}
        for integ in integrators:
            entry[integ] = break_rate(law, ref, rates, integrator=integ)
        out["cases"].append(entry)
    return out
