"""Unicycle kinematics (2.1) and the coordinates the laws are written in: the goal frame (every law
regulates to its goal as if it were the origin), polar coordinates (3.1) and the tracking error of
chapter 4, whose dynamics are derived here from (2.1) (the printed (4.3) has a sign error).

Parameters
----------
x, y, theta : float or ndarray
    A pose (m, m, rad): in the world frame, or in the goal frame where a function says so.
xg, yg, thg : float or ndarray
    A pose in the goal frame (m, m, rad).
goal : (x_d, y_d, theta_d)
    The goal pose in the world frame.
angle : float or ndarray
    An angle (rad).
v, omega : float or ndarray
    Driving (m/s) and steering (rad/s) velocity.
r, gamma : float or ndarray
    Polar coordinates (3.1): distance to the goal (m) and angle (rad).
xd, yd, thd : float or ndarray
    Reference pose of chapter 4 (y_d = theta_d = 0 there).
e1, e2, e3 : float or ndarray
    Tracking error of chapter 4.
vd, omega_d : float or ndarray
    Reference velocities (m/s, rad/s).
regulates_heading : bool
    Whether the law steers the heading to the goal's (False for the DFL laws).
"""
from __future__ import annotations

import math

import numpy as np

ArrayLike = float | np.ndarray

__all__ = ["wrap", "unicycle", "to_goal_frame", "from_goal_frame", "goal_error", "polar", "polar_rates",
           "tracking_error", "tracking_error_rates"]


def wrap(angle: ArrayLike) -> ArrayLike:
    """Wrap an angle to (-pi, pi].

    Examples
    --------
    >>> wrap(3 * math.pi / 2)
    -1.5707963267948966
    >>> float(wrap(-math.pi))
    3.141592653589793
    """
    if isinstance(angle, float):
        a = (angle + math.pi) % (2.0 * math.pi) - math.pi
        return math.pi if a == -math.pi else a
    a = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    # np.mod maps +pi to -pi; the thesis' convention (and ours) keeps +pi
    a = np.where(a == -np.pi, np.pi, a)
    return a if np.ndim(a) else float(a)


def unicycle(theta: ArrayLike, v: ArrayLike, omega: ArrayLike) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Kinematic unicycle (2.1): x' = v cos(theta), y' = v sin(theta), theta' = omega.

    The one right-hand side of every simulator (``simulate``, the batch, the robot model, turtlesim).
    """
    if isinstance(theta, float):
        return v * math.cos(theta), v * math.sin(theta), omega
    return v * np.cos(theta), v * np.sin(theta), omega


def to_goal_frame(x: ArrayLike, y: ArrayLike, theta: ArrayLike,
                  goal: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Pose expressed in the goal frame: the goal becomes (0, 0, 0).

    Examples
    --------
    >>> [round(float(c), 12) for c in to_goal_frame(1.0, 1.0, 0.0, goal=(1.0, 0.0, math.pi / 2))]
    [1.0, 0.0, -1.570796326795]
    """
    xd, yd, thd = goal
    c, s = np.cos(thd), np.sin(thd)
    dx, dy = x - xd, y - yd
    return c * dx + s * dy, -s * dx + c * dy, theta - thd


def from_goal_frame(xg: ArrayLike, yg: ArrayLike, thg: ArrayLike,
                    goal: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Inverse of :func:`to_goal_frame`: a goal-frame pose back in the world frame."""
    xd, yd, thd = goal
    c, s = np.cos(thd), np.sin(thd)
    return xd + c * xg - s * yg, yd + s * xg + c * yg, thg + thd


def goal_error(xg: ArrayLike, yg: ArrayLike, thg: ArrayLike, regulates_heading: bool = True) -> ArrayLike:
    """The goal error of a goal-frame pose, ``|position error| + |wrap(heading error)|`` (m + rad).

    ``regulates_heading=False`` (the DFL laws, section 2.3) leaves the heading out. The one
    definition behind every stop test, result and settling time.
    """
    if isinstance(xg, float) and isinstance(yg, float):
        err = math.hypot(xg, yg)
        return err + abs(wrap(float(thg))) if regulates_heading else err
    err = np.hypot(xg, yg)
    return err + np.abs(wrap(thg)) if regulates_heading else err


def polar(x: ArrayLike, y: ArrayLike, theta: ArrayLike) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Polar coordinates (3.1) of a goal-frame pose, angles wrapped to (-pi, pi].

    ``r = |(x, y)|``, gamma = atan2(y, x) - theta + pi (heading to goal direction), delta = gamma + theta.
    Both angles are undefined at r = 0, where the simulators stop.

    Examples
    --------
    >>> r, gamma, delta = polar(-1.0, -1.0, 0.0)
    >>> round(r, 6), round(gamma, 6), round(delta, 6)
    (1.414214, 0.785398, 0.785398)
    """
    if isinstance(x, float) and isinstance(y, float) and isinstance(theta, float):
        gamma = wrap(math.atan2(y, x) - theta + math.pi)
        return math.hypot(x, y), gamma, wrap(gamma + theta)
    r = np.hypot(x, y)
    gamma = wrap(np.arctan2(y, x) - theta + np.pi)
    delta = wrap(gamma + theta)
    return r, gamma, delta


def polar_rates(r: ArrayLike, gamma: ArrayLike, v: ArrayLike, omega: ArrayLike) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Polar kinematics (3.2): r' = -v cos(gamma), gamma' = sin(gamma) v / r - omega, delta' = sin(gamma) v / r."""
    s = np.sin(gamma) / r * v
    return -v * np.cos(gamma), s - omega, s


def tracking_error(x: ArrayLike, y: ArrayLike, theta: ArrayLike,
                   xd: ArrayLike, yd: ArrayLike = 0.0, thd: ArrayLike = 0.0) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Rotated tracking error of chapter 4: e = R(theta) (x_d - x, y_d - y, theta_d - theta), e3 wrapped."""
    if isinstance(theta, float):  # scalar path (see wrap)
        c, s = math.cos(theta), math.sin(theta)
        dx, dy = xd - x, yd - y
        return c * dx + s * dy, -s * dx + c * dy, wrap(float(thd - theta))
    c, s = np.cos(theta), np.sin(theta)
    dx, dy = xd - x, yd - y
    return c * dx + s * dy, -s * dx + c * dy, wrap(thd - theta)


def tracking_error_rates(e1: ArrayLike, e2: ArrayLike, e3: ArrayLike, v: ArrayLike, omega: ArrayLike,
                         vd: ArrayLike, omega_d: ArrayLike = 0.0) -> tuple[ArrayLike, ArrayLike, ArrayLike]:
    """Error dynamics, derived from :func:`tracking_error` along (2.1): e1' = v_d cos e3 - v + omega e2,
    e2' = v_d sin e3 - omega e1 (the printed (4.3) has "+ e1 omega": errata), e3' = omega_d - omega."""
    return vd * np.cos(e3) - v + omega * e2, vd * np.sin(e3) - omega * e1, omega_d - omega
