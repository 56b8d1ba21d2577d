"""Desired-velocity generators of chapter 4: the heating function (4.4) and the damped oscillator (4.8)-(4.9).

Both move a fictitious reference along the goal's x axis (y_d = 0, theta_d = 0, omega_d = 0);
their states (x_d, and v_dx for the oscillator) are integrated with the robot's pose.

Parameters
----------
reference : {"heating", "oscillator"}
    The generator, (4.4) or (4.8)-(4.9).
t : float or ndarray
    Time (s).
aux : list
    The generator's state: [x_d] or [x_d, v_dx].
e2 : float or ndarray
    Lateral tracking error (m), felt by the heating function.
k5 : float
    Steepness of the heating function (4.4).
vd : float or ndarray
    Desired velocity (m/s).
p : dict
    Resolved law parameters (k4, k5, xd0; kd, kn2, xd0, vd0).
"""
from __future__ import annotations

import numpy as np

ArrayLike = float | np.ndarray

__all__ = ["REFERENCES", "n_states", "initial_state", "heating", "velocity", "state_rates"]

#: the generators, by name; the first is the default of every chapter-4 law
REFERENCES = ("heating", "oscillator")


def n_states(reference: str) -> int:
    """Number of generator states: x_d (heating) or (x_d, v_dx) (oscillator).

    Examples
    --------
    >>> n_states("heating"), n_states("oscillator")
    (1, 2)
    """
    return {"heating": 1, "oscillator": 2}[reference]


def initial_state(reference: str, p: dict) -> list[float]:
    """[x_d(0)] or [x_d(0), v_dx(0)], from the parameters ``xd0`` and ``vd0``."""
    if reference == "heating":
        return [p["xd0"]]
    return [p["xd0"], p["vd0"]]


def heating(t: ArrayLike, e2: ArrayLike, k5: float) -> ArrayLike:
    """Heating function g(e, t) = (exp(k5 e2) - 1)/(exp(k5 e2) + 1) sin t = tanh(k5 e2/2) sin t (4.4)."""
    return np.tanh(0.5 * k5 * e2) * np.sin(t)


def velocity(reference: str, t: ArrayLike, aux: list, e2: ArrayLike, p: dict) -> ArrayLike:
    """v_d(t): -k4 x_d + g(e, t) (4.4) for heating, v_dx (4.9) for the oscillator."""
    if reference == "heating":
        return -p["k4"] * aux[0] + heating(t, e2, p["k5"])
    return aux[1]


def state_rates(reference: str, aux: list, vd: ArrayLike, p: dict) -> list:
    """x_d' = v_d, and for the oscillator v_dx' = -kd v_dx - kn2 x_d (4.9)."""
    if reference == "heating":
        return [vd]
    return [aux[1], -p["kd"] * aux[1] - p["kn2"] * aux[0]]
