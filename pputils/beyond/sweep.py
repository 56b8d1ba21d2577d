"""Grid and Monte Carlo sweeps of :func:`pputils.beyond.robot.simulate_robot_batch`, serially or on Dask.

Not part of the core: ``import pputils`` does not import this module, and this module
imports Dask (``dask.distributed``) only inside :func:`run_sweep` when a cluster is used,
and pyarrow only in :func:`write_parquet` / :func:`read_parquet`.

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

The work is cut into tasks, one per (case, law-parameter combination, chunk of robot
combinations); a task is one vectorized batch over its robot combinations x starts. Each
task's noise seed is ``seed + task index``, so the rows do not depend on where or in
which order the tasks ran: a sweep on a cluster equals the same sweep run serially.

Work budget: every task is one robot batch, whose work (steps x (LOOP_WORK + columns), see
:func:`pputils.beyond.robot.run_work`) must fit :data:`pputils.beyond.robot.MAX_WORK`; :func:`expand` checks
every task before any runs and refuses the spec with a ``ValueError`` naming the task and what
to change (a smaller ``chunk``, fewer starts, a shorter ``t_final`` or a larger ``dt``).
The whole sweep has a budget too: the sum of the tasks' work must fit ``max_work`` (a spec key
or an argument of :func:`run_sweep`, default :data:`SWEEP_MAX_WORK`), also checked up front,
before the random starts are drawn.

The result is a table, one row per (case, combination, start), with the settings in its
columns and the per-run summary of :class:`pputils.beyond.robot.RobotBatch`; the spec and the
package versions are stored beside it (Parquet schema metadata under ``pputils_sweep``).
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
from .robot import MAX_WORK, PIONEER_3DX, Robot, check_work, run_work, simulate_robot_batch
from ..verification.montecarlo import MAX_POSES

__all__ = ["expand", "run_task", "run_sweep", "write_parquet", "read_parquet", "ROBOT_FIELDS", "SWEEP_MAX_WORK"]

ROBOT_FIELDS = tuple(f.name for f in fields(Robot))
#: robot attributes that may vary across the columns of one batch
VECTOR_FIELDS = ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay")
#: grid names that are shorthands for several robot attributes
SHORTHANDS = ("speed_scale", "noise")
#: robot combinations per task (one batch)
CHUNK = 8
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
    chunk = checks.count(spec.get("chunk", CHUNK), "chunk", "robot combinations per task")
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
            "seed": int(seed), "study": study, "chunk": int(chunk), "max_work": int(max_work)}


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
        One task per (case, law-parameter combination, chunk of robot combinations).

    Raises
    ------
    ValueError
        For a bad spec (the entry is named), a task over :data:`pputils.beyond.robot.MAX_WORK`, a
        sweep over ``max_work`` (both checked before any start is drawn), or random starts
        the sampler cannot find (:func:`pputils.verification.montecarlo.sample_poses`).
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
    _check_sweep_work(s, len(robot_combos), len(law_combos), n_starts)
    tasks = []
    for ci, case in enumerate(s["cases"]):
        q0s = _starts(case, s["starts"])
        for lc in law_combos:
            params = {**case.get("params", {}), **dict(zip(law_names, lc))}
            _check_task_work(case, q0s, s, min(s["chunk"], len(robot_combos)), len(tasks))
            for j in range(0, len(robot_combos), s["chunk"]):
                tasks.append({"index": len(tasks), "case": ci, "law": case["law"], "reference": case.get("reference"),
                              "params": params, "law_grid": dict(zip(law_names, lc)),
                              "robot_names": robot_names, "robot_combos": robot_combos[j:j + s["chunk"]],
                              "robot": s["robot"], "q0s": q0s.tolist(), "t_final": s["t_final"], "dt": s["dt"],
                              "goal_tol": s["goal_tol"], "r_stop": s["r_stop"], "seed": s["seed"] + len(tasks),
                              "study": s["study"]})
    return tasks


def _t_final(case: dict, s: dict) -> float:
    """The horizon of a case's runs: the spec's, else the law's own (for its reference)."""
    if s["t_final"] is not None:
        return s["t_final"]
    law, reference = law_and_reference(case["law"], case.get("reference"))
    return float(law.t_final[reference or "none"])


def _check_sweep_work(s: dict, n_robot: int, n_law: int, n_starts: int) -> None:
    """``ValueError`` stating the total and the limit when the sweep's work is over ``max_work``."""
    chunk = s["chunk"]
    total = 0
    for case in s["cases"]:
        t_final = _t_final(case, s)
        if not t_final / s["dt"] < 2.0 ** 62:
            raise ValueError(f"t_final = {t_final:g} s at dt = {s['dt']:g} s is too many steps for a sweep")
        per_law = sum(run_work(t_final, s["dt"], min(chunk, n_robot - j) * n_starts) for j in range(0, n_robot, chunk))
        total += n_law * per_law
    if total > s["max_work"]:
        raise ValueError(
            f"the sweep is {total:.3g} pose-steps of work ({len(s['cases'])} case(s) x {n_law} law-parameter "
            f"combination(s) x {n_robot} robot combination(s) x {n_starts} start(s)), over its budget max_work = "
            f"{s['max_work']:.3g} (default SWEEP_MAX_WORK = {SWEEP_MAX_WORK:.3g}, ~4 min on 2 cores): fewer grid "
            "values or starts, a shorter t_final or a larger dt cut it, or raise max_work (--max-work)")


def _check_task_work(case: dict, q0s: np.ndarray, s: dict, n_combos: int, index: int) -> None:
    """``ValueError`` naming the task when its robot batch would be over :data:`pputils.beyond.robot.MAX_WORK`."""
    t_final = _t_final(case, s)
    try:
        check_work(t_final, s["dt"], n_combos * len(q0s), MAX_WORK)
    except ValueError as exc:
        raise ValueError(f"sweep task {index} (law {case['law']}, {n_combos} robot combination(s) x {len(q0s)} "
                         f"start(s)): {exc}; a smaller 'chunk' or fewer starts cut the task") from None


def run_task(task: dict) -> dict:
    """Run one task: returns its rows as a dict of equal-length column lists."""
    q0s = np.asarray(task["q0s"], dtype=float)
    n_s = q0s.shape[0]
    combos = task["robot_combos"]
    n_c = len(combos)
    base = dict(task["robot"])
    # per-column robot attributes: combos x starts, combo-major
    per_col: dict = {}
    for ci, combo in enumerate(combos):
        vals = {}
        for name, value in zip(task["robot_names"], combo):
            vals.update(_robot_values(name, value))
        for name, value in vals.items():
            per_col.setdefault(name, [None] * n_c)[ci] = value
    attrs = dict(base)
    for name, values in per_col.items():
        if name not in VECTOR_FIELDS:
            if len(set(map(repr, values))) > 1:
                raise ValueError(f"robot attribute {name} cannot vary inside one batch; put it in 'cases' or "
                                 "use chunk = 1")
            attrs[name] = values[0]
            continue
        if name in ("wheel_speed_max", "omega_max", "accel_max"):
            if all(v is None for v in values):
                attrs[name] = None
                continue
            values = [math.inf if v is None else v for v in values]  # None (off) is an infinite limit
        attrs[name] = np.repeat(np.asarray(values, dtype=float), n_s)
    attrs["seed"] = int(task["seed"])
    robot = Robot(**attrs)
    Q = np.tile(q0s, (n_c, 1))
    res = simulate_robot_batch(task["law"], Q, robot, task["t_final"], reference=task["reference"], dt=task["dt"],
                               goal_tol=task["goal_tol"], r_stop=task["r_stop"], **task["params"])
    n = n_c * n_s
    rows: dict = {"study": [task["study"]] * n, "task": [task["index"]] * n, "case": [task["case"]] * n,
                  "law": [task["law"]] * n, "reference": [task["reference"] or ""] * n,
                  "start": list(range(n_s)) * n_c, "x0": Q[:, 0].tolist(), "y0": Q[:, 1].tolist(),
                  "theta0": Q[:, 2].tolist()}
    for name, value in task["law_grid"].items():
        rows[name] = [float(value)] * n
    for k, name in enumerate(task["robot_names"]):
        rows[name] = [float("nan") if c[k] is None else float(c[k]) for c in combos for _ in range(n_s)]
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


def _map(fn, items: list, scheduler: str | None, workers: int | None, serial: bool, threads_per_worker: int,
         processes: bool) -> tuple[list, dict]:
    """``[fn(item) for item in items]``, in this process (``serial``) or on Dask; and where it ran.

    Without ``scheduler`` a ``distributed.LocalCluster`` on loopback only: worker processes over
    tcp on 127.0.0.1, or threads in this process (``processes=False``, inproc); it is closed after.
    """
    if serial:
        return [fn(it) for it in items], {"mode": "serial", "workers": 1}
    from dask.distributed import Client, LocalCluster  # only here: not a core dependency
    cluster = None
    if scheduler is None:
        net = {"host": "127.0.0.1"} if processes else {}
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=threads_per_worker, processes=processes,
                               dashboard_address="127.0.0.1:0", **net)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        parts = client.gather(client.map(fn, items, pure=False))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return parts, {"mode": "local" if scheduler is None else "scheduler", "workers": n_workers}


def run_sweep(spec: dict, scheduler: str | None = None, workers: int | None = None, serial: bool = False,
              threads_per_worker: int = 1, processes: bool = True, max_work: int | None = None) -> tuple[dict, dict]:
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

    Returns
    -------
    table : dict
        Column name -> list of values, one row per (case, combination, start).
    meta : dict
        The spec, task and row counts, where it ran, the wall time and the package versions.

    Raises
    ------
    ValueError
        For a bad spec or a sweep over its budget (see :func:`expand`).
    """
    tasks = expand(spec, max_work)
    t0 = time.perf_counter()
    parts, where = _map(run_task, tasks, scheduler, workers, serial, threads_per_worker, processes)
    wall = time.perf_counter() - t0
    table = _concat(parts)
    meta = {"spec": spec, "n_tasks": len(tasks), "n_rows": len(table["task"]), **where,
            "wall_s": round(wall, 3), "versions": _versions()}
    return table, meta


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
    """(columns as numpy arrays, metadata) of a file written by :func:`write_parquet`."""
    import pyarrow.parquet as pq
    tab = pq.read_table(path)
    meta = json.loads(tab.schema.metadata[b"pputils_sweep"].decode())
    cols = {name: np.asarray(tab.column(name).to_numpy(zero_copy_only=False)) for name in tab.column_names}
    return cols, meta


# ----------------------------------------------------------------------------- Monte Carlo certification

def _certify_chunk(args: tuple) -> dict:
    law, q0s, reference, params = args
    from ..verification.montecarlo import run_batch
    return run_batch(law, np.asarray(q0s, dtype=float), reference, **params)


def certify(law: str, n: int, seed: int, reference: str | None = None, *, chunk: int = 250,
            scheduler: str | None = None, workers: int | None = None, serial: bool = False,
            processes: bool = True, **params) -> dict:
    """:func:`pputils.verification.montecarlo.certify` with the poses cut into chunks run on Dask.

    The same seeded poses as the serial certification; each chunk is one
    :func:`~pputils.verification.montecarlo.run_batch` on a worker, and the statistics are
    computed from the joined per-pose arrays (the batch integrator advances each pose with
    its own step, so a pose's result does not depend on the chunk it is in; the tests check
    the equality). Returns the certification dict plus ``"dask"``: mode, workers, wall time.
    """
    from ..verification.montecarlo import check_arguments, rounded, sample_poses, statistics
    L, ref, _ = check_arguments(law, reference, params, bounded=True)
    chunk = checks.count(chunk, "chunk", "poses per Dask task")
    q0s, acc = sample_poses(law, n, seed, reference, **params)
    items = [(law, q0s[i:i + chunk].tolist(), reference, params) for i in range(0, len(q0s), chunk)]
    t0 = time.perf_counter()
    parts, where = _map(_certify_chunk, items, scheduler, workers, serial, 1, processes)
    cat = np.concatenate
    res = {"reached": cat([p["reached"] for p in parts]), "time_to_goal": cat([p["time_to_goal"] for p in parts]),
           "final_error": cat([p["final_error"] for p in parts]), "status": cat([p["status"] for p in parts]),
           "min_margin": {k: cat([p["min_margin"][k] for p in parts]) for k in parts[0]["min_margin"]},
           "violated": {k: cat([p["violated"][k] for p in parts]) for k in parts[0]["violated"]}}
    bins = np.linspace(0.0, L.t_final[ref or "none"], 31)
    out = statistics(res, q0s, bins)
    out.update({"law": law, "reference": reference, "seed": seed, "acceptance": rounded(acc)})
    out["dask"] = {**where, "wall_s": round(time.perf_counter() - t0, 3), "chunks": len(items)}
    return out
