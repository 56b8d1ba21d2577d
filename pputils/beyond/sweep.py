"""Grid and Monte Carlo sweeps of :func:`pputils.beyond.robot.simulate_robot_batch`, serially or on Dask.

Not part of the core: ``import pputils`` does not import this module, and this module
imports Dask (``dask.distributed``) only in :func:`pputils.tasks.run_tasks` when a cluster is used,
pyarrow only where Parquet is written or read, and tqdm only for a progress bar on a terminal.

A *spec* is a plain dict (JSON on the command line)::

    {"cases": [{"law": "3.16c"}, {"law": "4.23", "reference": "oscillator", "params": {"k1": 5}}],
     "grid": {"wheel_speed_max": [0.5, 1.2, null], "delay": [0, 0.05]},
     "starts": {"n": 32, "seed": 1, "box": 2.0},
     "robot": {"control_period": 0.01, "omega_max": null},
     "t_final": 20, "dt": 0.001, "goal_tol": 0.01, "seed": 0, "study": "my-sweep"}

``grid`` names robot attributes (:class:`pputils.beyond.robot.Robot`) or law parameters; the sweep
runs every combination of the grid for every case and every start. ``starts`` is either
``{"n", "seed", "box"}`` (seeded feasible poses of
:func:`pputils.verification.montecarlo.sample_poses`, drawn per case) or
``{"poses": [[x, y, theta], ...]}``. ``robot`` holds fixed robot attributes, each a single
number or ``null`` (``saturation``: ``"clip"`` or ``"scale"``). A robot value ``"speed_scale"``
in the grid scales both Pioneer 3-DX speed limits (1.2 m/s rim speed and 300 deg/s) by the
given factor (null = no limit).

``null`` (``none`` on the command line) switches a robot effect off, in the grid and in
``robot``: no limit for ``wheel_speed_max``, ``omega_max``, ``accel_max`` and ``speed_scale``
(their columns hold NaN), continuous control for ``control_period``, and 0 for ``delay``,
``tau``, ``noise_xy``, ``noise_theta`` and ``noise`` (no delay, no lag, no noise: the value
is replaced by 0 before the runs, and the column holds 0). The other robot attributes and
the law parameters must be numbers.

Every part of the spec is checked by :func:`expand` before anything runs (``ValueError``
naming the entry): each case is ``{"law": key, "reference": name (optional), "params":
{name: number} (optional)}`` with a known law key, a reference that law takes and parameter
names the law knows; grid entries are non-empty lists of numbers (or null as above).

The work is cut into tasks (:func:`expand`): per case and law-parameter combination, the runs
(robot combinations x starts, combination-major) are cut into chunks of :func:`task_size` runs,
each one vectorized robot batch: the largest batch within the per-task budget
:data:`pputils.beyond.robot.MAX_WORK`, cut smaller so that a sweep makes at least
:data:`MIN_TASKS` tasks (never below :data:`MIN_RUNS` runs); the spec's ``chunk`` caps the runs
per task. Combinations whose fixed robot attributes differ (``control_period``,
``saturation``, ...) are never in one batch. The per-task budget is the sweep's own business;
the user's is the whole sweep's: the sum of the tasks' work (:func:`pputils.beyond.robot.run_work`)
must fit ``max_work`` (a spec key or an argument of :func:`run_sweep`, default
:data:`SWEEP_MAX_WORK`), checked before the random starts are drawn.

The rows do not depend on the cut, on where or in which order the tasks ran: each run's noise
generator is seeded from (``seed``, its start), so the runs from one start see the same noise
in every combination (common random numbers), and the choices that change how a batch is
integrated are made for the whole group of combinations (see :func:`_groups`). A sweep on a
cluster equals the same sweep run serially.

Results (:func:`run_sweep` with ``out``, ``--out`` on the command line): a Parquet dataset, one
part file per task written as soon as it ends, the spec, the package versions and the task
count in each part's metadata (schema key ``pputils_sweep``). The same command with the same
``out`` reads the parts already there and runs only the others; a directory written by another
spec or version is refused. Ctrl-C or a killed worker loses at most the tasks in flight (Dask
runs a dead worker's task again on another). The result is a table, one row per (case,
combination, start), with the settings in its columns and the per-run summary of
:class:`pputils.beyond.robot.RobotBatch`.
"""
from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import fields

import numpy as np

from .. import checks
from ..registry import law_and_reference
from ..verification.batch import check_poses
from ..tasks import run_tasks
from .robot import LOOP_WORK, MAX_WORK, PIONEER_3DX, Robot, run_work, simulate_robot_batch
from ..verification.montecarlo import MAX_POSES

__all__ = ["expand", "task_size", "run_task", "run_sweep", "write_part", "write_parquet", "read_parquet", "ROBOT_FIELDS", "SWEEP_MAX_WORK"]

ROBOT_FIELDS = tuple(f.name for f in fields(Robot))
#: robot attributes that may vary across the columns of one batch
VECTOR_FIELDS = ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay")
#: grid names that are shorthands for several robot attributes
SHORTHANDS = ("speed_scale", "noise")
#: tasks a sweep is cut into at least (when it has MIN_TASKS x MIN_RUNS runs), so that workers share it
MIN_TASKS = 8
#: fewest runs per task the cut aims at (half the loop's fixed price per step, LOOP_WORK): a task of
#: fewer runs spends most of its time in that price, so cutting smaller costs more CPU than it saves
MIN_RUNS = 250
#: robot attributes (and shorthands) for which null means 0: no delay, no lag, no noise
ZERO_WHEN_OFF = ("delay", "tau", "noise_xy", "noise_theta", "noise")
#: robot attributes (and shorthands) for which null means "no limit" / continuous control
NONE_ALLOWED = ("wheel_speed_max", "omega_max", "accel_max", "speed_scale", "control_period")
#: default total work of one sweep, in pose-steps: the sum over its tasks of
#: :func:`pputils.beyond.robot.run_work` (t_final, dt, robot combinations x starts). The specs of
#: :func:`pputils.beyond.limit_studies.specs` need (measured) 4.3e7 (each one-limit scan of the polar
#: laws), 8.3e7 (those of the chapter-4 laws), 1.74e8 (map-polar), 2.70e8 (design-polar),
#: 2.08e8 (design-tv) and 3.36e8 (map-tv, the largest); the default is ~1.5 times that. At
#: ~15 s per 3.2e7 pose-steps on 2 quiet cores, a sweep at the budget runs ~4 min serially.
SWEEP_MAX_WORK = 510_000_000


def _robot_values(name: str, value) -> dict:
    """Robot attributes set by one grid value (expands the shorthands)."""
    if name == "speed_scale":
        if value is None:
            return {"wheel_speed_max": None, "omega_max": None}
        return {"wheel_speed_max": PIONEER_3DX.wheel_speed_max * value, "omega_max": PIONEER_3DX.omega_max * value}
    if name == "noise":  # one number: sigma_xy in m and sigma_theta in rad
        return {"noise_xy": value, "noise_theta": value}
    return {name: value}


def _check_spec(spec: dict, max_work=None) -> dict:
    if not isinstance(spec, dict):
        raise ValueError(f"a sweep spec must be a dict, got a {type(spec).__name__}")
    known = {"cases", "grid", "starts", "robot", "t_final", "dt", "goal_tol", "r_stop", "seed", "study", "chunk",
             "max_work"}
    unknown = sorted(set(map(str, spec)) - known)
    if unknown:
        raise ValueError(f"unknown sweep spec key(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    cases = spec.get("cases")
    if not cases or not isinstance(cases, list):
        raise ValueError("sweep spec needs 'cases': a non-empty list of {law, reference, params}")
    cases = [_check_case(c, i) for i, c in enumerate(cases)]
    grid = spec.get("grid", {})
    if grid is None:
        grid = {}
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a dict of name -> list of values, got {grid!r}")
    grid = {name: _check_grid_values(name, values) for name, values in grid.items()}
    robot = spec.get("robot", {})
    if robot is None:
        robot = {}
    if not isinstance(robot, dict):
        raise ValueError(f"robot must be a dict of robot attribute -> value, got {robot!r}")
    robot = {name: _check_robot_value(name, value) for name, value in robot.items()}
    starts = spec.get("starts", {"n": 16, "seed": 0})
    if not isinstance(starts, dict) or ("poses" not in starts and not _count(starts.get("n"))):
        raise ValueError("starts must be {'n': N, 'seed': S} with N a positive integer, or "
                         "{'poses': [[x, y, theta], ...]}")
    if "poses" not in starts and starts["n"] > MAX_POSES:
        raise ValueError(f"starts.n = {str(starts['n'])[:20]}{'...' if len(str(starts['n'])) > 20 else ''} is over "
                         f"the limit MAX_POSES = {MAX_POSES} of the start sampler")
    if "poses" in starts:
        check_poses(starts["poses"], "starts.poses")
    extra = sorted(set(map(str, starts)) - {"n", "seed", "box", "poses"})
    if extra:
        raise ValueError(f"unknown key(s) {', '.join(extra)} in starts; known: n, seed, box, poses")
    if "seed" in starts:
        checks.count(starts["seed"], "starts.seed", "seed of the random starts", zero=True)
    if "box" in starts:
        checks.positive(starts["box"], "starts.box")
    chunk = spec.get("chunk")
    chunk = None if chunk is None else int(checks.count(chunk, "chunk", "runs per task"))
    seed = checks.count(spec.get("seed", 0), "seed", "noise seed of the first task", zero=True)
    if max_work is None:
        max_work = spec.get("max_work", SWEEP_MAX_WORK)
    max_work = checks.count(max_work, "max_work", "total pose-steps of the sweep")
    study = spec.get("study", "")
    if not isinstance(study, str):
        raise ValueError(f"study = {study!r} must be a string (the name stored in every row)")
    return {"grid": grid, "starts": starts, "robot": robot, "cases": cases,
            "t_final": checks.optional_positive(spec.get("t_final"), "t_final"),
            "dt": checks.positive(spec.get("dt", 1e-3), "dt"),
            "goal_tol": checks.nonnegative(spec.get("goal_tol", 1e-3), "goal_tol"),
            "r_stop": checks.nonnegative(spec.get("r_stop", 1e-3), "r_stop"),
            "seed": int(seed), "study": study, "chunk": chunk, "max_work": int(max_work)}


def _check_case(case, index: int) -> dict:
    """A case as {law, reference?, params?}, or ``ValueError`` naming what is wrong with it."""
    where = f"sweep case {index}"
    if not isinstance(case, dict):
        raise ValueError(f"{where} = {case!r} must be a dict {{'law': key, 'reference': name, 'params': {{...}}}}")
    if "law" not in case:
        raise ValueError(f"{where} {case!r} has no 'law'")
    extra = sorted(set(map(str, case)) - {"law", "reference", "params"})
    if extra:
        raise ValueError(f"{where} has unknown key(s) {', '.join(extra)}; known: law, reference, params")
    law = case["law"]
    reference = case.get("reference")
    if reference is not None and not isinstance(reference, str):
        raise ValueError(f"{where}: reference = {reference!r} must be a string ('heating', 'oscillator') or absent")
    params = case.get("params", {})
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise ValueError(f"{where}: params = {params!r} must be a dict of parameter name -> number")
    try:
        L, _ = law_and_reference(law, reference, params)
        checks.params(params, f"(law {L.key})")
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    out = dict(case)
    if "params" in case:
        out["params"] = params
    return out


def _check_grid_values(name, values) -> list:
    """The values of one grid entry (null -> 0 for the effects of ZERO_WHEN_OFF), or ``ValueError`` naming it."""
    if not isinstance(name, str):
        raise ValueError(f"grid names must be strings, got {name!r}")
    if not isinstance(values, list) or not values:
        raise ValueError(f"grid values of {name} must be a non-empty list, got {values!r}")
    return [_check_setting(f"grid {name}", name, v) for v in values]


def _check_robot_value(name, value):
    if name not in ROBOT_FIELDS:
        raise ValueError(f"robot attribute {name!r} unknown; known: {', '.join(ROBOT_FIELDS)}")
    if name == "saturation":
        if value not in ("clip", "scale"):
            raise ValueError(f"robot saturation = {value!r} must be 'clip' or 'scale'")
        return value
    if name == "seed":
        raise ValueError("robot attribute seed is set per task (the spec's 'seed' + task index): use the spec's 'seed'")
    return _check_setting(f"robot {name}", name, value)


def _check_setting(where: str, name: str, value):
    """One robot or law-parameter value: a finite real number, or null where it means "off"."""
    if value is None:
        if name in ZERO_WHEN_OFF:
            return 0.0
        if name in NONE_ALLOWED:
            return None
        kind = "robot attribute" if name in ROBOT_FIELDS else "law parameter"
        raise ValueError(f"{where}: null is not allowed for the {kind} {name} (null switches off only "
                         f"{', '.join(NONE_ALLOWED + ZERO_WHEN_OFF)})")
    if name == "saturation" and where.startswith("grid"):
        if value not in ("clip", "scale"):
            raise ValueError(f"{where}: {value!r} must be 'clip' or 'scale'")
        return value
    if not checks.is_real(value):
        raise ValueError(f"{where}: {value!r} must be a single finite real number{' or null' * (name in NONE_ALLOWED + ZERO_WHEN_OFF)}"
                         f" (got a {type(value).__name__})")
    checks.real(value, where)
    return value


def _count(value) -> bool:
    """A positive integer (booleans and floats are not)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value > 0


def _starts(case: dict, starts: dict) -> np.ndarray:
    if "poses" in starts:
        return np.asarray(starts["poses"], dtype=float).reshape(-1, 3)
    from ..verification.montecarlo import sample_poses
    q, _ = sample_poses(case["law"], starts["n"], starts.get("seed", 0), reference=case.get("reference"),
                        box=starts.get("box", 2.0), **case.get("params", {}))
    return q


def expand(spec: dict, max_work: int | None = None) -> list[dict]:
    """The tasks of a sweep (plain dicts, picklable), in a fixed order.

    Parameters
    ----------
    spec : dict
        The sweep (see the module docstring).
    max_work : int, optional
        Budget of the whole sweep in pose-steps (default: the spec's ``max_work``, else
        :data:`SWEEP_MAX_WORK`).

    Returns
    -------
    list of dict
        One task per (case, law-parameter combination, run of robot combinations the same
        batch can hold, chunk of its runs); see :func:`task_size`.

    Raises
    ------
    ValueError
        For a bad spec (the entry is named), a sweep over ``max_work`` (checked before any
        start is drawn), or random starts the sampler cannot find
        (:func:`pputils.verification.montecarlo.sample_poses`).
    """
    s = _check_spec(spec, max_work)
    robot_names = [n for n in s["grid"] if n in ROBOT_FIELDS or n in SHORTHANDS]
    law_names = [n for n in s["grid"] if n not in robot_names]
    robot_combos = list(itertools.product(*[s["grid"][n] for n in robot_names])) or [()]
    law_combos = list(itertools.product(*[s["grid"][n] for n in law_names])) or [()]
    n_starts = len(s["starts"]["poses"]) if "poses" in s["starts"] else int(s["starts"]["n"])
    for ci, case in enumerate(s["cases"]):  # law-parameter names of the grid, before any work
        try:
            law_and_reference(case["law"], case.get("reference"), dict(zip(law_names, law_combos[0])))
        except ValueError as exc:
            raise ValueError(f"sweep grid, case {ci}: {exc}") from None
    n_runs = len(s["cases"]) * len(law_combos) * len(robot_combos) * n_starts
    _check_sweep_work(s, len(robot_combos), len(law_combos), n_starts, n_runs)
    groups = _groups(robot_names, robot_combos, s)
    tasks = []
    for ci, case in enumerate(s["cases"]):
        q0s = _starts(case, s["starts"])
        size = task_size(_t_final(case, s), s["dt"], n_runs, s["chunk"])
        for lc in law_combos:
            params = {**case.get("params", {}), **dict(zip(law_names, lc))}
            for robot, vector, members in groups:
                runs = [(c, i) for c in members for i in range(len(q0s))]
                n_parts = -(-len(runs) // size)  # chunks of at most size runs, as equal as possible
                for j in range(n_parts):
                    part = runs[j * len(runs) // n_parts:(j + 1) * len(runs) // n_parts]
                    tasks.append({"index": len(tasks), "case": ci, "law": case["law"],
                                  "reference": case.get("reference"), "params": params,
                                  "law_grid": dict(zip(law_names, lc)), "robot_names": robot_names,
                                  "robot": robot, "vector": vector, "combos": [robot_combos[c] for c, _ in part],
                                  "starts": [i for _, i in part], "q0s": [q0s[i].tolist() for _, i in part],
                                  "seeds": [_start_seed(s["seed"], i) for _, i in part], "t_final": s["t_final"],
                                  "dt": s["dt"], "goal_tol": s["goal_tol"], "r_stop": s["r_stop"],
                                  "study": s["study"]})
    return tasks


def task_size(t_final: float, dt: float, n_runs: int, chunk: int | None = None) -> int:
    """Runs per task of a sweep of ``n_runs`` runs over ``t_final`` s at the step ``dt``.

    The largest batch within the per-task budget :data:`pputils.beyond.robot.MAX_WORK`
    (``steps x (LOOP_WORK + runs)``, at least one run), cut so that the sweep makes at least
    :data:`MIN_TASKS` tasks, but not below :data:`MIN_RUNS` runs (the loop's fixed price per
    step would dominate); ``chunk`` (the spec's) caps it further. :func:`expand` cuts each
    group of runs into chunks of at most this size, as equal as possible.

    Parameters
    ----------
    t_final, dt : float
        Horizon and step of the case's runs (s).
    n_runs : int
        Runs of the whole sweep.
    chunk : int, optional
        At most this many runs per task.

    Returns
    -------
    int
        Runs per task (>= 1).
    """
    fit = max(1, MAX_WORK // int(round(t_final / dt)) - LOOP_WORK)
    size = min(fit, max(MIN_RUNS, -(-n_runs // MIN_TASKS)))
    return max(1, min(size, chunk or size))


def _start_seed(seed: int, start: int) -> int:
    """Noise seed of every run from start ``start``: the same whatever task the run is in."""
    return int(np.random.SeedSequence([seed, start]).generate_state(1)[0])


def _groups(names: list, combos: list, s: dict) -> list[tuple[dict, list, list]]:
    """Consecutive robot combinations one batch can hold: (fixed attributes, per-run names, members).

    A batch holds one value of each attribute outside :data:`VECTOR_FIELDS`. The choices that
    change the integration of a whole batch are made here, for the group, so that they do not
    depend on how the group is cut into tasks: a limit that is off in some combinations is an
    infinite one, and a group in which any combination needs a sampled controller runs
    sampled throughout (``control_period`` = ``dt``, as :class:`pputils.beyond.robot.Robot`
    does by default).
    """
    values = []
    for combo in combos:
        vals = {}
        for name, value in zip(names, combo):
            vals.update(_robot_values(name, value))
        values.append(vals)
    runs: list[list] = []
    for c, vals in enumerate(values):
        key = repr(sorted((k, v) for k, v in vals.items() if k not in VECTOR_FIELDS))
        if runs and runs[-1][0] == key:
            runs[-1][1].append(c)
        else:
            runs.append([key, [c]])
    out = []
    for _, members in runs:
        robot = dict(s["robot"])
        robot.update({k: v for k, v in values[members[0]].items() if k not in VECTOR_FIELDS})
        cols = {k: [values[c].get(k, robot.get(k)) for c in members]
                for k in sorted({k for c in members for k in values[c] if k in VECTOR_FIELDS})}
        robot.update({k: None for k, col in cols.items() if all(v is None for v in col)})
        vector = [k for k, col in cols.items() if any(v is not None for v in col)]
        probe = dict(robot, **{k: np.asarray([math.inf if v is None else v for v in cols[k]]) for k in vector})
        if robot.get("control_period") is None and Robot(**probe).sampled:
            robot["control_period"] = s["dt"]
        out.append((robot, vector, members))
    return out


def _check_sweep_work(s: dict, n_robot: int, n_law: int, n_starts: int, n_runs: int | None = None) -> None:
    """``ValueError`` stating the total and the limit when the sweep's work is over ``max_work``."""
    n_runs = n_runs or len(s["cases"]) * n_law * n_robot * n_starts
    total = 0
    for case in s["cases"]:
        t_final = _t_final(case, s)
        if not t_final / s["dt"] < 2.0 ** 62:
            raise ValueError(f"t_final = {t_final:g} s at dt = {s['dt']:g} s is too many steps for a sweep")
        size = task_size(t_final, s["dt"], n_runs, s["chunk"])
        n_tasks = n_law * -(-n_robot * n_starts // size)  # (more if fixed attributes split the combinations)
        total += run_work(t_final, s["dt"], 0) * n_tasks + round(t_final / s["dt"]) * n_law * n_robot * n_starts
    if total > s["max_work"]:
        raise ValueError(
            f"the sweep is {total:.3g} pose-steps of work ({len(s['cases'])} case(s) x {n_law} law-parameter "
            f"combination(s) x {n_robot} robot combination(s) x {n_starts} start(s)), over its budget max_work = "
            f"{s['max_work']:.3g} (default SWEEP_MAX_WORK = {SWEEP_MAX_WORK:.3g}, ~4 min on 2 cores): fewer grid "
            "values or starts, a shorter t_final or a larger dt cut it, or raise max_work (--max-work)")


def _t_final(case: dict, s: dict) -> float:
    """The horizon of a case's runs: the spec's, else the law's own (for its reference)."""
    if s["t_final"] is not None:
        return s["t_final"]
    law, reference = law_and_reference(case["law"], case.get("reference"))
    return float(law.t_final[reference or "none"])


def run_task(task: dict) -> dict:
    """Run one task (a dict of :func:`expand`): its rows as a dict of equal-length column lists.

    Parameters
    ----------
    task : dict
        One task of :func:`expand`.

    Returns
    -------
    dict
        Column name -> list, one entry per run of the task.
    """
    Q = np.asarray(task["q0s"], dtype=float).reshape(-1, 3)
    n = len(Q)
    attrs = dict(task["robot"])
    per_run = [{} for _ in range(n)]
    for k, combo in enumerate(task["combos"]):
        for name, value in zip(task["robot_names"], combo):
            per_run[k].update(_robot_values(name, value))
    for name in task["vector"]:
        col = [v.get(name, attrs.get(name)) for v in per_run]
        attrs[name] = np.asarray([math.inf if v is None else v for v in col], dtype=float)
    noisy = any(np.any(np.asarray(attrs.get(k, 0.0)) > 0) for k in ("noise_xy", "noise_theta"))
    attrs["seed"] = np.asarray(task["seeds"], dtype=np.uint64) if noisy else 0
    t_final = _t_final(task, {"t_final": task["t_final"]})
    res = simulate_robot_batch(task["law"], Q, Robot(**attrs), t_final, reference=task["reference"],
                               dt=task["dt"], goal_tol=task["goal_tol"], r_stop=task["r_stop"],
                               max_work=max(MAX_WORK, run_work(t_final, task["dt"], n)), **task["params"])
    rows: dict = {"study": [task["study"]] * n, "task": [task["index"]] * n, "case": [task["case"]] * n,
                  "law": [task["law"]] * n, "reference": [task["reference"] or ""] * n,
                  "start": list(task["starts"]), "x0": Q[:, 0].tolist(), "y0": Q[:, 1].tolist(),
                  "theta0": Q[:, 2].tolist()}
    for name, value in task["law_grid"].items():
        rows[name] = [float(value)] * n
    for k, name in enumerate(task["robot_names"]):
        rows[name] = [float("nan") if c[k] is None else float(c[k]) for c in task["combos"]]
    for name, col in res.as_columns().items():
        arr = np.asarray(col)
        rows[name] = arr.astype(bool).tolist() if arr.dtype == bool else arr.astype(float).tolist()
    return rows


def _concat(parts: list[dict]) -> dict:
    names: list[str] = []
    for p in parts:
        for k in p:
            if k not in names:
                names.append(k)
    out = {k: [] for k in names}
    for p in parts:
        n = len(p["task"])
        for k in names:
            out[k].extend(p.get(k, [float("nan")] * n))
    return out


def run_sweep(spec: dict, scheduler: str | None = None, workers: int | None = None, serial: bool = False,
              threads_per_worker: int = 1, processes: bool = True, max_work: int | None = None,
              out: str | None = None, progress: bool | None = None) -> tuple[dict, dict]:
    """Run a sweep; returns (table as a dict of columns, metadata).

    Parameters
    ----------
    spec : dict
        The sweep (see the module docstring).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: start a
        ``distributed.LocalCluster`` of ``workers`` processes on this machine.
    workers : int, optional
        Workers of the local cluster (default 2).
    serial : bool
        Run the tasks one after the other in this process (no Dask).
    threads_per_worker, processes : optional
        Of the local cluster (``processes=False``: threads in this process, for tests).
    max_work : int, optional
        Budget of the whole sweep in pose-steps (sum of :func:`pputils.beyond.robot.run_work` over
        the tasks); default the spec's ``max_work``, else :data:`SWEEP_MAX_WORK`. A sweep over
        it is refused before anything runs.
    out : str, optional
        Directory of a Parquet dataset, one part per task, each written as soon as its task
        ends (:func:`write_part`). The parts already there are not run again (a sweep that was
        interrupted resumes); a directory written by another spec or pputils version is refused.
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).

    Returns
    -------
    table : dict
        Column name -> list of values, one row per (case, combination, start).
    meta : dict
        The spec, task and row counts (``n_resumed``: tasks read back from ``out``), where it
        ran, the wall time and the package versions.

    Raises
    ------
    ValueError
        For a bad spec or a sweep over its budget (see :func:`expand`), or an ``out`` that
        holds another sweep.
    """
    tasks = expand(spec, max_work)
    stored = {"spec": _spec_key(spec), "versions": _versions(), "n_tasks": len(tasks)}
    have = _existing_parts(out, stored) if out else {}
    todo = [t for t in tasks if t["index"] not in have]
    t0 = time.perf_counter()
    write = (lambda k, rows: write_part(rows, stored, out, todo[k]["index"])) if out else None
    parts, where = run_tasks(run_task, todo, scheduler, workers, serial, threads_per_worker, processes,
                             done=write, progress=progress, desc="sweep")
    wall = time.perf_counter() - t0
    new = {t["index"]: p for t, p in zip(todo, parts)}
    table = _concat([new[t["index"]] if t["index"] in new else have[t["index"]] for t in tasks])
    meta = {"spec": spec, "n_tasks": len(tasks), "n_resumed": len(have), "n_rows": len(table["task"]), **where,
            "wall_s": round(wall, 3), "versions": stored["versions"]}
    return table, meta


def _spec_key(spec: dict) -> dict:
    """The spec as stored (JSON types), without the budget (raising it does not change a row)."""
    return {k: v for k, v in json.loads(json.dumps(spec)).items() if k != "max_work"}


def _part_path(out: str, index: int) -> str:
    import os
    return os.path.join(out, f"part-{index:06d}.parquet")


def write_part(rows: dict, stored: dict, out: str, index: int) -> None:
    """Write one task's rows as ``out/part-NNNNNN.parquet`` (atomically: a temporary file, renamed).

    Parameters
    ----------
    rows : dict
        The task's columns (:func:`run_task`).
    stored : dict
        Spec, versions and task count, stored as JSON under the schema key ``pputils_sweep``.
    out : str
        Directory of the dataset (made if missing).
    index : int
        The task's index.
    """
    import os

    import pyarrow as pa
    import pyarrow.parquet as pq
    os.makedirs(out, exist_ok=True)
    path = _part_path(out, index)
    tab = pa.table(rows).replace_schema_metadata({"pputils_sweep": json.dumps({**stored, "task": index},
                                                                              sort_keys=True)})
    pq.write_table(tab, path + ".tmp", compression="zstd")
    os.replace(path + ".tmp", path)


def _existing_parts(out: str, stored: dict) -> dict:
    """Rows of the parts already in ``out`` by task index; ``ValueError`` if they belong to another sweep."""
    import glob
    import os

    import pyarrow.parquet as pq
    have = {}
    for path in sorted(glob.glob(os.path.join(out, "part-*.parquet"))):
        tab = pq.read_table(path)
        meta = json.loads(tab.schema.metadata[b"pputils_sweep"].decode())
        if meta["spec"] != stored["spec"]:
            raise ValueError(f"--out {out} holds the parts of another sweep spec ({path}): resuming would mix "
                             "their rows; give another --out, or delete it to start afresh")
        if meta["versions"] != stored["versions"]:
            raise ValueError(f"--out {out} was written with other package versions ({meta['versions']}, now "
                             f"{stored['versions']}): give another --out, or delete it to start afresh")
        have[meta["task"]] = tab.to_pydict()
    return have


def _versions() -> dict:
    import numpy
    import scipy

    from .. import __version__
    return {"pputils": __version__, "numpy": numpy.__version__, "scipy": scipy.__version__}


def write_parquet(table: dict, meta: dict, path: str, stable: bool = True) -> None:
    """Write the table to Parquet with the metadata (JSON) under the schema key ``pputils_sweep``.

    ``stable`` drops the wall time and worker count from the stored metadata, so that the
    same sweep gives the same file wherever it ran.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq
    m = dict(meta)
    if stable:
        for k in ("wall_s", "workers", "mode"):
            m.pop(k, None)
    tab = pa.table(table)
    tab = tab.replace_schema_metadata({"pputils_sweep": json.dumps(m, sort_keys=True)})
    pq.write_table(tab, path, compression="zstd")


def read_parquet(path: str) -> tuple[dict, dict]:
    """(columns as numpy arrays, metadata) of a file of :func:`write_parquet` or a dataset of :func:`run_sweep`.

    Parameters
    ----------
    path : str
        The file, or the directory of part files (read in task order; the metadata is that
        of its parts, without the part's own ``task``).
    """
    import glob
    import os

    import pyarrow.parquet as pq
    files = sorted(glob.glob(os.path.join(path, "part-*.parquet"))) if os.path.isdir(path) else [path]
    tabs = [pq.read_table(f) for f in files]
    meta = json.loads(tabs[0].schema.metadata[b"pputils_sweep"].decode())
    meta.pop("task", None) if len(files) > 1 or os.path.isdir(path) else None
    table = _concat([t.to_pydict() for t in tabs])
    cols = {name: np.asarray([np.nan if v is None else v for v in col]) if None in col else np.asarray(col)
            for name, col in table.items()}
    return cols, meta
