"""A small, reproducible gain tuner for the comparison of Fig 4.15.

The thesis compares the three bounded time-varying laws (4.17), (4.20), (4.23)
"properly tuned" without saying how. Here the tuning is an explicit optimisation:

Criterion
    J = integral over [0, T] of the goal error |(x, y)| + |theta| (IAE of the pose error),
    T = 30 s, plus a penalty 100 (peak|v|/v_max - 1) and 100 (peak|omega|/omega_max - 1)
    for each input that exceeds its limit (v_max = 3 m/s, omega_max = 6 rad/s), so that
    the laws are compared at a similar input effort. A run that is infeasible (parameter
    out of range, bound crossed, integration failure) costs +inf.
Search
    Coordinate search from the thesis' figure settings: for each parameter in turn
    (k1, k2, k3; with the oscillator also kd, kn2), try it multiplied by each of
    ``FACTORS``, keep the best if it lowers J; two passes over the parameters.
    Deterministic: the order of parameters and factors is fixed and ties keep the
    current value. The runs of the search use a looser integrator tolerance
    (rtol 1e-6, atol 1e-8) than the figures, to keep the search to ~15 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..registry import get_law
from ..simulation import SimulationError, prepare, simulate

__all__ = ["Criterion", "cost", "tune", "tuned", "TuningResult", "FACTORS"]

FACTORS = (0.5, 0.7, 1.4, 2.0)
PARAMS = {"heating": ("k1", "k2", "k3"), "oscillator": ("k1", "k2", "k3", "kd", "kn2")}


@dataclass(frozen=True)
class Criterion:
    """The tuning criterion (see the module docstring)."""

    t_final: float = 30.0
    v_max: float = 3.0
    omega_max: float = 6.0
    penalty: float = 100.0


@dataclass
class TuningResult:
    """Outcome of :func:`tune`: the best parameters, their cost, and the cost of the start."""

    law: str
    reference: str
    params: dict
    cost: float
    start_cost: float
    evaluations: int
    history: list = field(default_factory=list)


def cost(law: str, reference: str, q0=(-1.0, -1.0, 0.0), criterion: Criterion = Criterion(), **params) -> float:
    """The criterion J of one run (``inf`` if the run is infeasible)."""
    try:
        res = simulate(law, q0, t_final=criterion.t_final, reference=reference, dt=0.02, rtol=1e-6, atol=1e-8,
                       **params)
    except (ValueError, SimulationError):
        return math.inf
    err = res.goal_error
    # pad to T: a run that stopped at the goal keeps its (tiny) final error
    j = float(np.trapezoid(err, res.t)) + float(err[-1]) * (criterion.t_final - float(res.t[-1]))
    for peak, limit in ((np.max(np.abs(res.v)), criterion.v_max), (np.max(np.abs(res.omega)), criterion.omega_max)):
        j += criterion.penalty * max(0.0, float(peak) / limit - 1.0)
    return j


def tune(law: str, reference: str, q0=(-1.0, -1.0, 0.0), criterion: Criterion = Criterion(),
         names: tuple[str, ...] | None = None, factors: tuple[float, ...] = FACTORS, passes: int = 2) -> TuningResult:
    """Coordinate search on the parameters ``names`` of ``law`` (see the module docstring).

    Parameters
    ----------
    law : str
        ``"4.17"``, ``"4.20"`` or ``"4.23"`` (any chapter-4 law works).
    reference : {"heating", "oscillator"}
    q0 : initial pose
    criterion : Criterion
    names : parameter names to tune; default k1, k2, k3 (+ kd, kn2 with the oscillator)
    factors : multipliers tried for each parameter
    passes : number of sweeps over the parameters

    Returns
    -------
    TuningResult
    """
    defaults = prepare(get_law(law), q0, reference=reference).p  # defaults resolved (kd = 0.8 rho0 ...)
    names = names or PARAMS[reference]
    current = {n: float(defaults[n]) for n in names}
    best = cost(law, reference, q0, criterion, **current)
    start, n_eval, history = best, 1, [(dict(current), best)]
    for _ in range(passes):
        for name in names:
            base = current[name]
            for f in factors:
                trial = {**current, name: base * f}
                j = cost(law, reference, q0, criterion, **trial)
                n_eval += 1
                if j < best - 1e-9:
                    best, current = j, trial
                    history.append((dict(current), best))
    rounded = {k: float(f"{v:.4g}") for k, v in current.items()}
    return TuningResult(law, reference, rounded, best, start, n_eval, history)


@lru_cache(maxsize=64)
def _tuned(law: str, reference: str, q0: tuple) -> tuple:
    return tuple(tune(law, reference, q0).params.items())


def tuned(law: str, reference: str, q0=(-1.0, -1.0, 0.0), *, x0: float | None = None, y0: float | None = None,
          theta0: float | None = None) -> dict:
    """The tuned parameters of ``law`` with ``reference`` from ``q0`` (a component may be
    replaced by ``x0``, ``y0``, ``theta0``), cached per session."""
    from .polar import initial_pose
    return dict(_tuned(law, reference, initial_pose(q0, x0, y0, theta0)))
