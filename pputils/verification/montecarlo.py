"""Monte Carlo certification of the performance bounds: seeded feasible poses, gains, statistics.

Sampling
    Initial positions are uniform in the square [-box, box]^2 around the goal and headings
    uniform in (-pi, pi]; a pose is kept when :func:`pputils.simulation.prepare` accepts it
    (every bounded coordinate strictly inside its bound at t = 0, the law defined there).
    This rejection sampling is uniform over the feasible set. Poses closer than ``r_min``
    to the goal are dropped (the polar coordinates (3.1) are singular at r = 0), and for the
    DFL laws of section 2.3 so are poses that have the goal almost abeam (|xi(0)| < 0.05 r(0)),
    where the map back to omega divides by xi(0) ~ 0.

Gains
    :func:`sample_gains` draws the parameters the thesis leaves free inside the ranges it
    states (gains > 0, k3 >= 1 for (3.5), 0 < M <= 1, rho0 > rho_inf > 0, l > 0,
    kd < 2 sqrt(kn2) for (4.8)), in bounded boxes of our choosing (:data:`GAIN_RANGES`).

Batch integration
    :func:`pputils.batch.simulate_batch` integrates all poses at once. If that module is not
    importable, :func:`_batch_fallback` loops over :func:`pputils.simulate` (slow: small N only).
"""
from __future__ import annotations

import math
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from ..laws import LAWS, bounded_cases, get_law, polar_laws
from ..simulation import BoundViolation, SimulationError, prepare, simulate

__all__ = ["BOUNDED", "POLAR", "GAIN_RANGES", "sample_poses", "sample_gains", "run_batch", "statistics",
           "certify", "gain_study", "time_to_goal_map"]

#: (law, reference) pairs whose law guarantees a bound, as certified on the Monte Carlo page
#: (derived from the registry: :func:`pputils.laws.bounded_cases`)
BOUNDED = bounded_cases()
#: polar laws (time-to-goal maps), derived from the registry
POLAR = polar_laws()

#: ranges of the random parameters: name -> (low, high, "log" | "lin"), per (law, reference);
#: a read-only view of the registry entries' ``gain_ranges``
GAIN_RANGES: Mapping[tuple, Mapping[str, tuple]] = MappingProxyType({
    (key, None if ref == "none" else ref): MappingProxyType(dict(ranges))
    for key, law in LAWS.items() for ref, ranges in law.gain_ranges.items()})

#: quantiles of the time to the goal reported by :func:`statistics`
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95, 1.0)


# ----------------------------------------------------------------------------- sampling

def _feasible(law: str, q0, reference, params) -> bool:
    try:
        s = prepare(law, q0, reference=reference, **params)
    except ValueError:
        return False
    if "xi0" in s.p:  # DFL laws: the map back to omega divides by xi(0)
        return abs(s.p["xi0"]) >= 0.05 * math.hypot(s.y0[0], s.y0[1])
    return True


def sample_poses(law: str, n: int, seed: int, reference: str | None = None, box: float = 2.0,
                 r_min: float = 0.05, **params) -> tuple[np.ndarray, float]:
    """``n`` seeded feasible initial poses for ``law`` (rejection sampling, see the module docstring).

    Parameters
    ----------
    law : str
        Law key.
    n, seed : int
        Number of poses and seed of ``numpy.random.default_rng``.
    reference : str, optional
        Reference generator of a chapter-4 law.
    box, r_min : float
        Positions uniform in [-box, box]^2 with distance to the goal >= r_min.
    **params
        Law parameters (they can change the feasible set, e.g. rho_bar of (4.20)).

    Returns
    -------
    q0s : ndarray, (n, 3)
    acceptance : float
        Fraction of the drawn poses that were feasible.
    """
    rng = np.random.default_rng(seed)
    out, drawn = [], 0
    while len(out) < n:
        m = max(64, 2 * (n - len(out)))
        cand = np.column_stack([rng.uniform(-box, box, m), rng.uniform(-box, box, m), rng.uniform(-np.pi, np.pi, m)])
        for q in cand:
            drawn += 1
            if math.hypot(q[0], q[1]) >= r_min and _feasible(law, q, reference, params):
                out.append(q)
                if len(out) == n:
                    break
    return np.array(out), n / drawn


def sample_gains(law: str, reference: str | None, n: int, seed: int) -> list[dict]:
    """``n`` seeded parameter sets drawn from :data:`GAIN_RANGES` (log- or linear-uniform).

    For the oscillator (4.8), ``kd_frac`` is turned into kd = kd_frac * 2 sqrt(kn2), which keeps
    the condition kd < 2 sqrt(kn2) that :mod:`pputils.references` checks.
    """
    rng = np.random.default_rng(seed)
    ranges = GAIN_RANGES[(law, reference)]
    out = []
    for _ in range(n):
        p = {}
        for name, (lo, hi, kind) in ranges.items():
            p[name] = float(np.exp(rng.uniform(np.log(lo), np.log(hi))) if kind == "log" else rng.uniform(lo, hi))
        if "kd_frac" in p:
            p["kd"] = p.pop("kd_frac") * 2.0 * math.sqrt(p["kn2"])
        out.append(p)
    return out


# ----------------------------------------------------------------------------- integration

def _batch_fallback(law: str, q0s: np.ndarray, reference=None, **params) -> dict:
    """Loop over :func:`pputils.simulate` (for small N only, when :mod:`pputils.batch` is missing)."""
    L = get_law(law)
    names = list(L.bounds(0.0, prepare(law, q0s[0], reference=reference, **params).p)) if L.bounds else []
    N = len(q0s)
    res = {"reached": np.zeros(N, bool), "time_to_goal": np.full(N, np.nan), "final_error": np.full(N, np.nan),
           "min_margin": {k: np.full(N, np.nan) for k in names}, "violated": {k: np.zeros(N, bool) for k in names},
           "status": np.full(N, "t_final", dtype="<U8")}
    for i, q in enumerate(q0s):
        try:
            s = simulate(law, q, reference=reference, **params)
        except BoundViolation as exc:
            res["violated"][exc.coordinate][i] = True
            res["status"][i] = "violated"
            continue
        except SimulationError:
            res["status"][i] = "failed"
            continue
        res["final_error"][i] = s.goal_error[-1]
        res["reached"][i] = s.status == "goal"
        ttg = s.time_to_goal()
        res["time_to_goal"][i] = np.nan if ttg is None else ttg
        res["status"][i] = s.status
        for k, m in s.margins().items():
            res["min_margin"][k][i] = m["margin"]
    return res


def run_batch(law: str, q0s: np.ndarray, reference: str | None = None, chunk: int = 1000, **params) -> dict:
    """Simulate every pose of ``q0s`` and return the per-pose arrays (fields of ``BatchResult``).

    Uses :func:`pputils.batch.simulate_batch` in chunks of ``chunk`` poses (or the slow
    fallback when that module is missing). Each pose is integrated with its own step, so the
    chunk size does not change the numbers; 1,000 poses keep every chunk well inside the batch's
    default work budget (:data:`pputils.batch.MAX_WORK`).
    """
    try:
        from ..batch import simulate_batch
    except ImportError:  # pragma: no cover - only before pputils.batch exists
        return _batch_fallback(law, q0s, reference, **params)
    parts = [simulate_batch(law, q0s[i:i + chunk], reference=reference, **params)
             for i in range(0, len(q0s), chunk)]
    cat = np.concatenate
    return {"reached": cat([b.reached for b in parts]), "time_to_goal": cat([b.time_to_goal for b in parts]),
            "final_error": cat([b.final_error for b in parts]), "status": cat([b.status for b in parts]),
            "min_margin": {k: cat([b.min_margin[k] for b in parts]) for k in parts[0].min_margin},
            "violated": {k: cat([b.violated[k] for b in parts]) for k in parts[0].violated}}


# ----------------------------------------------------------------------------- statistics

def _r(x: float, nd: int = 4):
    return None if x is None or not np.isfinite(x) else round(float(x), nd)


def statistics(res: dict, q0s: np.ndarray, bins: np.ndarray | None = None) -> dict:
    """Summary of one batch: violations, goal fraction, time-to-goal distribution, worst margin.

    Returns a JSON-ready dict (floats rounded): ``n``, ``violations`` per coordinate and in
    total, ``counterexample`` (first violating pose, or None), ``reached`` (at rest at the goal
    within the batch's ``stop_tol``), ``at_goal`` (final goal error < 0.01, also counting runs
    stopped at the polar singularity r ~ 0), ``within_tol`` (goal error below 0.01 at some time, i.e.
    a finite time to the goal), time-to-goal ``quantiles`` and ``histogram`` over ``bins``,
    ``worst_margin`` per coordinate and the pose where it occurred, and the ``status`` counts.
    """
    n = len(q0s)
    viol = {k: int(v.sum()) for k, v in res["violated"].items()}
    any_v = np.zeros(n, bool)
    for v in res["violated"].values():
        any_v |= v
    ttg = res["time_to_goal"]
    fin = ttg[np.isfinite(ttg)]
    # A margin <= 0 without a reported violation at a singular stop (r < R_MIN) is an artifact of
    # the batch integrator: the last step lands at r ~ 1e-12, where gamma (3.1) is undefined and
    # jumps by ~pi. Such poses are counted apart and left out of the worst margin.
    artifact = np.zeros(n, bool)
    inconsistent = np.zeros(n, bool)
    for k, m in res["min_margin"].items():
        bad = (m <= 0) & ~res["violated"][k]
        artifact |= bad & (res["status"] == "singular")
        inconsistent |= bad & (res["status"] != "singular")
    worst = {}
    for k, m in res["min_margin"].items():
        mm = np.where(artifact, np.inf, m)
        i = int(np.nanargmin(mm))
        worst[k] = {"margin": _r(mm[i], 6), "q0": [_r(x) for x in q0s[i]]}
    out = {"n": n, "violations": viol, "n_violating": int(any_v.sum()),
           "counterexample": [_r(x) for x in q0s[int(np.argmax(any_v))]] if any_v.any() else None,
           "reached": int(res["reached"].sum()), "reached_fraction": _r(res["reached"].mean()),
           "at_goal": int((res["final_error"] < 0.01).sum()),
           "at_goal_fraction": _r(np.mean(res["final_error"] < 0.01)),
           "within_tol": int(fin.size), "within_tol_fraction": _r(fin.size / n),
           "quantiles": {str(q): _r(np.quantile(fin, q), 3) for q in QUANTILES} if fin.size else {},
           "worst_margin": worst,
           "singular_artifacts": int(artifact.sum()),
           "singular_artifact_q0": [[_r(x) for x in q] for q in q0s[artifact][:5]],
           # a margin <= 0 without a reported violation anywhere else would be an integrator inconsistency
           "inconsistent": int(inconsistent.sum()),
           "status": {s: int(c) for s, c in zip(*np.unique(res["status"], return_counts=True))}}
    if bins is not None and fin.size:
        out["histogram"] = {"edges": [_r(b, 3) for b in bins], "counts": np.histogram(fin, bins)[0].tolist()}
    return out


def certify(law: str, n: int, seed: int, reference: str | None = None, bins=None, **params) -> dict:
    """Seeded poses, batch simulation and :func:`statistics` for one law (default parameters)."""
    q0s, acc = sample_poses(law, n, seed, reference, **params)
    res = run_batch(law, q0s, reference, **params)
    if bins is None:
        bins = np.linspace(0.0, get_law(law).t_final[reference or "none"], 31)
    out = statistics(res, q0s, bins)
    out.update({"law": law, "reference": reference, "seed": seed, "acceptance": _r(acc)})
    return out


def gain_study(law: str, reference: str | None, n_draws: int, poses_per_draw: int, seed: int) -> dict:
    """Random gains (:func:`sample_gains`) and, for each draw, random feasible poses.

    Returns :func:`statistics` over all draws together, plus the parameters of a
    violating draw (if any).
    """
    parts, poses, bad = [], [], None
    for j, p in enumerate(sample_gains(law, reference, n_draws, seed)):
        q0s, _ = sample_poses(law, poses_per_draw, seed + 1 + j, reference, **p)
        res = run_batch(law, q0s, reference, **p)
        if bad is None and any(v.any() for v in res["violated"].values()):
            bad = {k: _r(v, 6) for k, v in p.items()}
        parts.append(res)
        poses.append(q0s)
    cat = np.concatenate
    merged = {"reached": cat([r["reached"] for r in parts]), "time_to_goal": cat([r["time_to_goal"] for r in parts]),
              "final_error": cat([r["final_error"] for r in parts]), "status": cat([r["status"] for r in parts]),
              "min_margin": {k: cat([r["min_margin"][k] for r in parts]) for k in parts[0]["min_margin"]},
              "violated": {k: cat([r["violated"][k] for r in parts]) for k in parts[0]["violated"]}}
    out = statistics(merged, cat(poses))
    out.update({"law": law, "reference": reference, "seed": seed, "n_draws": n_draws,
                "poses_per_draw": poses_per_draw, "violating_params": bad})
    return out


def time_to_goal_map(law: str, n_grid: int = 25, headings=(0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi),
                     box: float = 2.0, **params) -> dict:
    """Time to the goal over a grid of initial positions, for a few initial headings.

    Grid points that are infeasible for the law (or at the goal) get ``None``; so do
    points that never come within 0.01 of the goal in the law's default horizon.
    """
    xs = np.linspace(-box, box, n_grid)
    maps = {}
    for th in headings:
        q = np.array([(x, y, th) for y in xs for x in xs])
        ok = np.array([math.hypot(x, y) > 1e-9 and _feasible(law, (x, y, th), None, params) for x, y, _ in q])
        ttg = np.full(len(q), np.nan)
        if ok.any():
            ttg[ok] = run_batch(law, q[ok], None, **params)["time_to_goal"]
        maps[_r(th, 6)] = [[_r(v, 3) for v in row] for row in ttg.reshape(n_grid, n_grid)]
    return {"law": law, "x": [_r(x) for x in xs], "headings": [_r(h, 6) for h in headings], "ttg": maps}


def simulate_compare(law: str, q0s: np.ndarray, reference: str | None = None, fn: Callable = simulate, **params) -> dict:
    """Time to the goal and smallest margin from :func:`pputils.simulate`, pose by pose.

    Used to show that the batch integrator agrees with :func:`pputils.simulate` on a sample.
    """
    ttg, margin = [], []
    for q in q0s:
        s = fn(law, q, reference=reference, **params)
        t = s.time_to_goal()
        ttg.append(np.nan if t is None else t)
        m = s.margins()
        margin.append(min(v["margin"] for v in m.values()) if m else np.nan)
    return {"time_to_goal": np.array(ttg), "min_margin": np.array(margin)}
