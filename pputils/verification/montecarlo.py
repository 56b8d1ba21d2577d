"""Monte Carlo certification of the performance bounds: seeded feasible poses, gains, statistics.

Sampling
    Initial positions are uniform in the square [-box, box]^2 around the goal and headings
    uniform in (-pi, pi]; a pose is kept when :func:`pputils.simulation.prepare` accepts it
    (every bounded coordinate strictly inside its bound at t = 0, the law defined there).
    This rejection sampling is uniform over the feasible set. Poses closer than ``r_min``
    to the goal are dropped (the polar coordinates (3.1) are singular at r = 0), and for the
    DFL laws of section 2.3 so are poses that have the goal almost abeam (|xi(0)| < 0.05 r(0)),
    where the map back to omega divides by xi(0) ~ 0.

    The law key, the reference and the parameter names and values are checked once, before
    any draw (``ValueError`` naming the bad one), so that a rejection always means "this
    pose is infeasible". The sampler draws at most :func:`draw_budget` poses
    (``min(MAX_DRAWS, MIN_DRAWS + DRAWS_PER_POSE * n)``: 200,000 draws are ~10-20 s of
    :func:`~pputils.simulation.prepare` on 2 loaded cores); when it has not found ``n``
    feasible poses by then it raises a ``ValueError`` stating the draws tried, the poses
    accepted and why the others were refused (bounds too tight for the box, ``r_min`` too
    large, parameters that leave no feasible start). At most :data:`MAX_POSES` poses are
    sampled per call. These budgets do not change the draws: the same seed gives the same poses.

Gains
    :func:`sample_gains` draws the parameters the thesis leaves free inside the ranges it
    states (gains > 0, k3 >= 1 for (3.5), 0 < M <= 1, rho0 > rho_inf > 0, l > 0,
    kd < 2 sqrt(kn2) for (4.8)), in bounded boxes of our choosing (:data:`GAIN_RANGES`).

Batch integration
    :func:`pputils.verification.batch.simulate_batch` integrates all poses at once. If that module is not
    importable, :func:`_batch_fallback` loops over :func:`pputils.simulate` (slow: small N only).
"""
from __future__ import annotations

import math
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from .. import checks
from ..registry import LAWS, bounded_cases, get_law, law_and_reference, polar_laws
from ..simulation import BoundViolation, SimulationError, prepare, simulate
from .batch import check_poses, simulate_batch

__all__ = ["BOUNDED", "POLAR", "GAIN_RANGES", "MAX_POSES", "MAX_DRAWS", "MIN_DRAWS", "DRAWS_PER_POSE",
           "draw_budget", "sample_poses", "sample_gains", "run_batch", "statistics",
           "certify", "gain_study", "time_to_goal_map", "MAP_MAX_POINTS"]

#: (law, reference) pairs whose law guarantees a bound, as certified on the Monte Carlo page
#: (derived from the registry: :func:`pputils.registry.bounded_cases`)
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

#: largest number of poses one call of :func:`sample_poses` (hence :func:`certify`, a sweep's
#: random starts) may ask for: 10 times the stored certification (10,000 poses per law); at the
#: lowest stored acceptance (0.25) the draw budget holds 50,000 poses
MAX_POSES = 100_000
#: most draws :func:`sample_poses` spends on one call, whatever ``n``: one draw is one
#: :func:`~pputils.simulation.prepare`, 50-100 us measured on 2 loaded cores, so 200,000 draws
#: end within ~20 s
MAX_DRAWS = 200_000
#: draws granted to any call (enough for acceptances down to ~1e-3 at small n)
MIN_DRAWS = 10_000
#: further draws granted per requested pose
DRAWS_PER_POSE = 100


def draw_budget(n: int) -> int:
    """Most poses :func:`sample_poses` draws to find ``n`` feasible ones.

    Parameters
    ----------
    n : int
        Number of feasible poses asked for.

    Returns
    -------
    int
        ``min(MAX_DRAWS, MIN_DRAWS + DRAWS_PER_POSE * n)``.

    Examples
    --------
    >>> draw_budget(4), draw_budget(10_000)
    (10400, 200000)
    """
    return min(MAX_DRAWS, MIN_DRAWS + DRAWS_PER_POSE * int(n))


def check_arguments(law, reference, params: dict, *, bounded: bool = False) -> tuple:
    """The law, its reference and the parameters checked once, before any draw: (Law, reference, params)."""
    L, reference = law_and_reference(law, reference, params)
    params = checks.params(params, f"(law {L.key})")
    if bounded and L.bounds is None:
        raise ValueError(f"law {L.key} guarantees no performance bound, so there is no bound to certify; "
                         f"the bounded laws: {', '.join(sorted({k for k, _ in BOUNDED}))}")
    return L, reference, params


def _rejection(law: str, q0, reference, params) -> str | None:
    """Why ``q0`` is not a feasible start (the message of :func:`prepare`, or the DFL abeam rule), or None."""
    try:
        s = prepare(law, q0, reference=reference, **params)
    except ValueError as exc:  # the arguments were checked before: the pose is infeasible
        return str(exc)
    if "xi0" in s.p and abs(s.p["xi0"]) < 0.05 * math.hypot(s.y0[0], s.y0[1]):
        return "DFL start with the goal almost abeam (|xi(0)| < 0.05 r(0))"
    return None


def _feasible(law: str, q0, reference, params) -> bool:
    return _rejection(law, q0, reference, params) is None


def sample_poses(law: str, n: int, seed: int, reference: str | None = None, box: float = 2.0,
                 r_min: float = 0.05, **params) -> tuple[np.ndarray, float]:
    """``n`` seeded feasible initial poses for ``law`` (rejection sampling, see the module docstring).

    Parameters
    ----------
    law : str
        Law key.
    n : int
        Number of poses, 1 to :data:`MAX_POSES`.
    seed : int
        Seed of ``numpy.random.default_rng``, >= 0.
    reference : str, optional
        Reference generator of a chapter-4 law.
    box : float
        Positions uniform in [-box, box]^2 (m, > 0).
    r_min : float
        Smallest distance to the goal of a kept pose (m, 0 <= r_min < box).
    **params
        Law parameters (they can change the feasible set, e.g. rho_bar of (4.20)).

    Returns
    -------
    q0s : ndarray, (n, 3)
    acceptance : float
        Fraction of the drawn poses that were feasible.

    Raises
    ------
    ValueError
        For a bad argument (named), or when :func:`draw_budget` ``(n)`` draws did not give
        ``n`` feasible poses (the message gives the draws, the accepted poses and the reasons).
    """
    law_obj, reference, params = check_arguments(law, reference, params)
    n = checks.count(n, "n", "number of poses", cap=MAX_POSES)
    seed = checks.count(seed, "seed", "seed of the random poses", zero=True)
    box = checks.positive(box, "box")
    r_min = checks.nonnegative(r_min, "r_min")
    if not r_min < box:
        raise ValueError(f"r_min = {r_min:g} must be smaller than box = {box:g}: every draw would be refused")
    budget = draw_budget(n)
    rng = np.random.default_rng(seed)
    out, drawn = [], 0
    near, refused, example = 0, 0, None
    while len(out) < n:
        if drawn >= budget:
            raise ValueError(_budget_message(law_obj.key, reference, n, drawn, len(out), near, refused, example,
                                             box, r_min))
        m = max(64, 2 * (n - len(out)))
        cand = np.column_stack([rng.uniform(-box, box, m), rng.uniform(-box, box, m), rng.uniform(-np.pi, np.pi, m)])
        for q in cand:
            if drawn >= budget:
                break
            drawn += 1
            if math.hypot(q[0], q[1]) < r_min:
                near += 1
                continue
            why = _rejection(law, q, reference, params)
            if why is None:
                out.append(q)
                if len(out) == n:
                    break
            else:
                refused += 1
                example = example or why
    return np.array(out), n / drawn


def _budget_message(law: str, reference, n: int, drawn: int, accepted: int, near: int, refused: int,
                    example: str | None, box: float, r_min: float) -> str:
    case = law + (f" with {reference}" if reference else "")
    msg = (f"sample_poses: {drawn:,} draws tried (the budget for n = {n:,}: min({MAX_DRAWS:,}, {MIN_DRAWS:,} + "
           f"{DRAWS_PER_POSE} n)), {accepted:,} feasible accepted for law {case}; {near:,} were closer than "
           f"r_min = {r_min:g} to the goal and {refused:,} infeasible")
    if near >= refused:
        cause = f"r_min = {r_min:g} is too large for box = {box:g}"
    else:
        cause = (f"the bounds (or these parameters) leave (almost) no feasible start in the box [-{box:g}, {box:g}]^2; "
                 f"e.g. {example}")
    return f"{msg}. Likely cause: {cause}. Ask for fewer poses, or loosen the bounds"


def sample_gains(law: str, reference: str | None, n: int, seed: int) -> list[dict]:
    """``n`` seeded parameter sets drawn from :data:`GAIN_RANGES` (log- or linear-uniform).

    For the oscillator (4.8), ``kd_frac`` is turned into kd = kd_frac * 2 sqrt(kn2), which keeps
    the condition kd < 2 sqrt(kn2) that :mod:`pputils.references` checks.
    """
    try:
        known = (law, reference) in GAIN_RANGES
    except TypeError:  # an unhashable key
        known = False
    if not known:
        raise ValueError(f"no gain ranges for law {law!r} with reference {reference!r}; known: "
                         f"{', '.join(f'{k}/{r}' if r else k for k, r in GAIN_RANGES)}")
    n = checks.count(n, "n", "parameter draws", cap=MAX_POSES)
    seed = checks.count(seed, "seed", "seed of the draws", zero=True)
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


def run_batch(law: str, q0s: np.ndarray, reference: str | None = None, chunk: int = 500, **params) -> dict:
    """Simulate every pose of ``q0s`` and return the per-pose arrays (fields of ``BatchResult``).

    Uses :func:`pputils.verification.batch.simulate_batch` in chunks of ``chunk`` poses (or the slow
    fallback when that module is missing). Each pose is integrated with its own step, so the
    chunk size does not change the numbers; 500 poses keep every chunk well inside the batch's
    default work budget (:data:`pputils.verification.batch.MAX_WORK`). With several chunks and
    stderr a terminal, a progress bar on stderr counts them.
    """
    chunk = checks.count(chunk, "chunk", "poses per batch")
    q0s = check_poses(q0s, "q0s")
    from ..tasks import progress_bar
    bar, parts = progress_bar(-(-len(q0s) // chunk), f"batch {law}", None if len(q0s) > chunk else False), []
    for i in range(0, len(q0s), chunk):
        parts.append(simulate_batch(law, q0s[i:i + chunk], reference=reference, **params))
        bar.update()
    bar.close()
    cat = np.concatenate
    return {"reached": cat([b.reached for b in parts]), "time_to_goal": cat([b.time_to_goal for b in parts]),
            "final_error": cat([b.final_error for b in parts]), "status": cat([b.status for b in parts]),
            "min_margin": {k: cat([b.min_margin[k] for b in parts]) for k in parts[0].min_margin},
            "violated": {k: cat([b.violated[k] for b in parts]) for k in parts[0].violated}}


def _run_task(item: tuple) -> dict:
    """One task of :func:`certify`: :func:`run_batch` of its poses."""
    law, q0s, reference, params = item
    return run_batch(law, q0s, reference, **params)


# ----------------------------------------------------------------------------- statistics

def rounded(x: float, nd: int = 4):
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
        worst[k] = {"margin": rounded(mm[i], 6), "q0": [rounded(x) for x in q0s[i]]}
    out = {"n": n, "violations": viol, "n_violating": int(any_v.sum()),
           "counterexample": [rounded(x) for x in q0s[int(np.argmax(any_v))]] if any_v.any() else None,
           "reached": int(res["reached"].sum()), "reached_fraction": rounded(res["reached"].mean()),
           "at_goal": int((res["final_error"] < 0.01).sum()),
           "at_goal_fraction": rounded(np.mean(res["final_error"] < 0.01)),
           "within_tol": int(fin.size), "within_tol_fraction": rounded(fin.size / n),
           "quantiles": {str(q): rounded(np.quantile(fin, q), 3) for q in QUANTILES} if fin.size else {},
           "worst_margin": worst,
           "singular_artifacts": int(artifact.sum()),
           "singular_artifact_q0": [[rounded(x) for x in q] for q in q0s[artifact][:5]],
           # a margin <= 0 without a reported violation anywhere else would be an integrator inconsistency
           "inconsistent": int(inconsistent.sum()),
           "status": {s: int(c) for s, c in zip(*np.unique(res["status"], return_counts=True))}}
    if bins is not None and fin.size:
        out["histogram"] = {"edges": [rounded(b, 3) for b in bins], "counts": np.histogram(fin, bins)[0].tolist()}
    return out


def certify(law: str, n: int, seed: int, reference: str | None = None, bins=None, *, chunk: int = 500,
            scheduler: str | None = None, workers: int | None = None, progress: bool | None = None,
            **params) -> dict:
    """Seeded poses, batch simulation and :func:`statistics` for one bounded law.

    The poses are cut into tasks of ``chunk`` poses, each one :func:`run_batch`, run through
    the task path of the sweeps (:func:`pputils.tasks.run_tasks`): in this process by default,
    on a Dask cluster with ``scheduler`` or ``workers``. Each pose is integrated with its own
    step, so neither the cut nor the place a task ran changes a number.

    Parameters
    ----------
    law : str
        Key of a law that guarantees a bound (:data:`BOUNDED`).
    n : int
        Number of poses, 1 to :data:`MAX_POSES`.
    seed : int
        Seed of the poses, >= 0.
    reference : str, optional
        Reference generator of a chapter-4 law (default heating).
    bins : array_like, optional
        Edges of the time-to-goal histogram (default 30 bins over the law's horizon).
    chunk : int
        Poses per task.
    scheduler : str, optional
        Address of a running Dask scheduler to run the tasks on.
    workers : int, optional
        Without ``scheduler``: run on a local Dask cluster of this many worker processes.
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).
    **params
        Law parameters (default: the law's).

    Returns
    -------
    dict
        :func:`statistics` plus ``law``, ``reference``, ``seed`` and ``acceptance``.

    Raises
    ------
    ValueError
        For a bad argument (named), a law without a bound, or no feasible poses within
        the sampler's draw budget (see :func:`sample_poses`).
    """
    L, ref, _ = check_arguments(law, reference, params, bounded=True)
    if bins is not None:
        reals = not isinstance(bins, (str, bytes)) and np.ndim(bins) == 1 and all(checks.is_real(b) for b in bins)
        edges = np.asarray(bins, dtype=float) if reals else np.zeros(0)
        if edges.size < 2 or not np.all(np.isfinite(edges)) or not np.all(np.diff(edges) > 0):
            raise ValueError(f"bins must be at least 2 increasing finite histogram edges (s), got {bins!r}")
        bins = edges
    chunk = checks.count(chunk, "chunk", "poses per task")
    q0s, acc = sample_poses(law, n, seed, reference, **params)
    from ..tasks import run_tasks
    items = [(law, q0s[i:i + chunk], reference, params) for i in range(0, len(q0s), chunk)]
    parts, _ = run_tasks(_run_task, items, scheduler, workers, serial=scheduler is None and workers is None,
                         progress=progress, desc=f"certify {law}")
    cat = np.concatenate
    res = {k: cat([p[k] for p in parts]) for k in ("reached", "time_to_goal", "final_error", "status")}
    res.update({k: {c: cat([p[k][c] for p in parts]) for c in parts[0][k]} for k in ("min_margin", "violated")})
    if bins is None:
        bins = np.linspace(0.0, L.t_final[ref or "none"], 31)
    out = statistics(res, q0s, bins)
    out.update({"law": law, "reference": reference, "seed": seed, "acceptance": rounded(acc)})
    return out


def gain_study(law: str, reference: str | None, n_draws: int, poses_per_draw: int, seed: int) -> dict:
    """Random gains (:func:`sample_gains`) and, for each draw, random feasible poses.

    Returns :func:`statistics` over all draws together, plus the parameters of a
    violating draw (if any).
    """
    check_arguments(law, reference, {})
    n_draws = checks.count(n_draws, "n_draws", "parameter draws")
    poses_per_draw = checks.count(poses_per_draw, "poses_per_draw", "poses per parameter draw", cap=MAX_POSES)
    parts, poses, bad = [], [], None
    for j, p in enumerate(sample_gains(law, reference, n_draws, seed)):
        q0s, _ = sample_poses(law, poses_per_draw, seed + 1 + j, reference, **p)
        res = run_batch(law, q0s, reference, **p)
        if bad is None and any(v.any() for v in res["violated"].values()):
            bad = {k: rounded(v, 6) for k, v in p.items()}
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


#: most grid points (n_grid**2 x headings) of one :func:`time_to_goal_map`, ~5.7 times the stored
#: maps (21 x 21 x 4 = 1,764 points); each point is a feasibility check (~0.1 ms) and a batch run
#: (1,000 poses of (3.13) took 1.8 s on 2 loaded cores), so ~20 s at the limit
MAP_MAX_POINTS = 10_000


def time_to_goal_map(law: str, n_grid: int = 25, headings=(0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi),
                     box: float = 2.0, **params) -> dict:
    """Time to the goal over a grid of initial positions, for a few initial headings.

    Grid points that are infeasible for the law (or at the goal) get ``None``; so do
    points that never come within 0.01 of the goal in the law's default horizon.

    Parameters
    ----------
    law : str
        A polar (or any) law key.
    n_grid : int
        Grid points per side; ``n_grid**2 * len(headings)`` must be at most
        :data:`MAP_MAX_POINTS`.
    headings : sequence of float
        Initial headings (rad), one map each.
    box : float
        Half-width of the square of initial positions (m).
    **params
        Law parameters.

    Returns
    -------
    dict
        ``law``, the grid ``x``, the ``headings`` and ``ttg``: per heading, the rows of times
        to the goal (None where infeasible or not reached).
    """
    check_arguments(law, None, params)
    n_grid = checks.count(n_grid, "n_grid", "grid points per side", cap=1000)
    box = checks.positive(box, "box")
    if isinstance(headings, (str, bytes)) or not hasattr(headings, "__len__") or len(headings) == 0:
        raise ValueError(f"headings must be a non-empty list of initial headings (rad), got {headings!r}")
    headings = [checks.real(h, f"headings[{i}]") for i, h in enumerate(headings)]
    if n_grid ** 2 * len(headings) > MAP_MAX_POINTS:
        raise ValueError(f"n_grid = {n_grid} with {len(headings)} heading(s) is {n_grid ** 2 * len(headings)} grid "
                         f"points, over MAP_MAX_POINTS = {MAP_MAX_POINTS}: use a coarser grid or fewer headings")
    xs = np.linspace(-box, box, n_grid)
    maps = {}
    for th in headings:
        q = np.array([(x, y, th) for y in xs for x in xs])
        ok = np.array([math.hypot(x, y) > 1e-9 and _feasible(law, (x, y, th), None, params) for x, y, _ in q])
        ttg = np.full(len(q), np.nan)
        if ok.any():
            ttg[ok] = run_batch(law, q[ok], None, **params)["time_to_goal"]
        maps[rounded(th, 6)] = [[rounded(v, 3) for v in row] for row in ttg.reshape(n_grid, n_grid)]
    return {"law": law, "x": [rounded(x) for x in xs], "headings": [rounded(h, 6) for h in headings], "ttg": maps}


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
