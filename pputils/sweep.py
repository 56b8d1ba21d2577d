"""Grid and Monte Carlo sweeps of :func:`pputils.robot.simulate_robot_batch`, serially or on Dask.

Not part of the core: ``import pputils`` does not import this module, and this module
imports Dask (``dask.distributed``) only inside :func:`run_sweep` when a cluster is used,
and pyarrow only in :func:`write_parquet` / :func:`read_parquet`.

A *spec* is a plain dict (JSON on the command line)::

    {"cases": [{"law": "3.16c"}, {"law": "4.23", "reference": "oscillator", "params": {"k1": 5}}],
     "grid": {"wheel_speed_max": [0.5, 1.2, null], "delay": [0, 0.05]},
     "starts": {"n": 32, "seed": 1, "box": 2.0},
     "robot": {"control_period": 0.01, "omega_max": null},
     "t_final": 20, "dt": 0.001, "goal_tol": 0.01, "seed": 0, "study": "my-sweep"}

``grid`` names robot attributes (:class:`pputils.robot.Robot`) or law parameters; the sweep
runs every combination of the grid for every case and every start. ``starts`` is either
``{"n", "seed", "box"}`` (seeded feasible poses of
:func:`pputils.verification.montecarlo.sample_poses`, drawn per case) or
``{"poses": [[x, y, theta], ...]}``. ``robot`` holds fixed robot attributes; ``null`` means
off. A robot value ``"speed_scale"`` in the grid scales both Pioneer 3-DX speed limits
(1.2 m/s rim speed and 300 deg/s) by the given factor (null = no limit).

The work is cut into tasks, one per (case, law-parameter combination, chunk of robot
combinations); a task is one vectorized batch over its robot combinations x starts. Each
task's noise seed is ``seed + task index``, so the rows do not depend on where or in
which order the tasks ran: a sweep on a cluster equals the same sweep run serially.

Work budget: every task is one robot batch, whose work (steps x (LOOP_WORK + columns), see
:func:`pputils.robot.run_work`) must fit :data:`pputils.robot.MAX_WORK`; :func:`expand` checks
every task before any runs and refuses the spec with a ``ValueError`` naming the task and what
to change (a smaller ``chunk``, fewer starts, a shorter ``t_final`` or a larger ``dt``).

The result is a table, one row per (case, combination, start), with the settings in its
columns and the per-run summary of :class:`pputils.robot.RobotBatch`; the spec and the
package versions are stored beside it (Parquet schema metadata under ``pputils_sweep``).
"""
from __future__ import annotations

import itertools
import json
import math
import time
from dataclasses import fields

import numpy as np

from . import checks
from .robot import MAX_WORK, PIONEER_3DX, Robot, _check_work, simulate_robot_batch
from .simulation import prepare

__all__ = ["expand", "run_task", "run_sweep", "write_parquet", "read_parquet", "ROBOT_FIELDS"]

ROBOT_FIELDS = tuple(f.name for f in fields(Robot))
#: robot attributes that may vary across the columns of one batch
VECTOR_FIELDS = ("wheel_speed_max", "omega_max", "tau", "accel_max", "noise_xy", "noise_theta", "delay")
#: grid names that are shorthands for several robot attributes
SHORTHANDS = ("speed_scale", "noise")
#: robot combinations per task (one batch)
CHUNK = 8


def _robot_values(name: str, value) -> dict:
    """Robot attributes set by one grid value (expands the shorthands)."""
    if name == "speed_scale":
        if value is None:
            return {"wheel_speed_max": None, "omega_max": None}
        return {"wheel_speed_max": PIONEER_3DX.wheel_speed_max * value, "omega_max": PIONEER_3DX.omega_max * value}
    if name == "noise":  # one number: sigma_xy in m and sigma_theta in rad
        return {"noise_xy": value, "noise_theta": value}
    return {name: value}


def _check_spec(spec: dict) -> dict:
    if not isinstance(spec, dict):
        raise ValueError("a sweep spec must be a dict")
    known = {"cases", "grid", "starts", "robot", "t_final", "dt", "goal_tol", "r_stop", "seed", "study", "chunk"}
    unknown = sorted(set(spec) - known)
    if unknown:
        raise ValueError(f"unknown sweep spec key(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    cases = spec.get("cases")
    if not cases or not isinstance(cases, list):
        raise ValueError("sweep spec needs 'cases': a non-empty list of {law, reference, params}")
    for c in cases:
        if "law" not in c:
            raise ValueError(f"sweep case {c!r} has no 'law'")
    grid = spec.get("grid", {})
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"grid values of {name} must be a non-empty list")
    for name in spec.get("robot", {}):
        if name not in ROBOT_FIELDS:
            raise ValueError(f"robot attribute {name!r} unknown; known: {', '.join(ROBOT_FIELDS)}")
    starts = spec.get("starts", {"n": 16, "seed": 0})
    if not isinstance(starts, dict) or ("poses" not in starts and not _count(starts.get("n"))):
        raise ValueError("starts must be {'n': N, 'seed': S} with N a positive integer, or "
                         "{'poses': [[x, y, theta], ...]}")
    if "poses" in starts:
        checks.poses(starts["poses"], "starts.poses")
    for name in ("seed", "box"):
        if name in starts:
            checks.real(starts[name], f"starts.{name}")
    chunk = spec.get("chunk", CHUNK)
    if not _count(chunk):
        raise ValueError(f"chunk = {chunk!r} must be a positive integer (robot combinations per task)")
    seed = spec.get("seed", 0)
    if not (_count(seed) or seed == 0):
        raise ValueError(f"seed = {seed!r} must be a non-negative integer")
    return {"grid": grid, "starts": starts, "robot": dict(spec.get("robot", {})), "cases": cases,
            "t_final": checks.optional_positive(spec.get("t_final"), "t_final"),
            "dt": checks.positive(spec.get("dt", 1e-3), "dt"),
            "goal_tol": checks.nonnegative(spec.get("goal_tol", 1e-3), "goal_tol"),
            "r_stop": checks.nonnegative(spec.get("r_stop", 1e-3), "r_stop"),
            "seed": int(seed), "study": str(spec.get("study", "")), "chunk": int(chunk)}


def _count(value) -> bool:
    """A positive integer (booleans and floats are not)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value > 0


def _starts(case: dict, starts: dict) -> np.ndarray:
    if "poses" in starts:
        return np.asarray(starts["poses"], dtype=float).reshape(-1, 3)
    from .verification.montecarlo import sample_poses
    q, _ = sample_poses(case["law"], int(starts["n"]), int(starts.get("seed", 0)), reference=case.get("reference"),
                        box=float(starts.get("box", 2.0)), **case.get("params", {}))
    return q


def expand(spec: dict) -> list[dict]:
    """The tasks of a sweep (plain dicts, picklable), in a fixed order."""
    s = _check_spec(spec)
    robot_names = [n for n in s["grid"] if n in ROBOT_FIELDS or n in SHORTHANDS]
    law_names = [n for n in s["grid"] if n not in robot_names]
    robot_combos = list(itertools.product(*[s["grid"][n] for n in robot_names])) or [()]
    law_combos = list(itertools.product(*[s["grid"][n] for n in law_names])) or [()]
    tasks = []
    for ci, case in enumerate(s["cases"]):
        q0s = _starts(case, s["starts"])
        for lc in law_combos:
            params = {**case.get("params", {}), **dict(zip(law_names, lc))}
            _check_task_work(case, params, q0s, s, min(s["chunk"], len(robot_combos)), len(tasks))
            for j in range(0, len(robot_combos), s["chunk"]):
                tasks.append({"index": len(tasks), "case": ci, "law": case["law"], "reference": case.get("reference"),
                              "params": params, "law_grid": dict(zip(law_names, lc)),
                              "robot_names": robot_names, "robot_combos": robot_combos[j:j + s["chunk"]],
                              "robot": s["robot"], "q0s": q0s.tolist(), "t_final": s["t_final"], "dt": s["dt"],
                              "goal_tol": s["goal_tol"], "r_stop": s["r_stop"], "seed": s["seed"] + len(tasks),
                              "study": s["study"]})
    return tasks


def _check_task_work(case: dict, params: dict, q0s: np.ndarray, s: dict, n_combos: int, index: int) -> None:
    """``ValueError`` naming the task when its robot batch would be over :data:`pputils.robot.MAX_WORK`."""
    t_final = s["t_final"]
    if t_final is None:  # the law's own horizon
        t_final = prepare(case["law"], q0s[0], (0.0, 0.0, 0.0), case.get("reference"), None, **params).t_final
    try:
        _check_work(t_final, s["dt"], n_combos * len(q0s), MAX_WORK)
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
              threads_per_worker: int = 1, processes: bool = True) -> tuple[dict, dict]:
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
    """
    tasks = expand(spec)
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

    from . import __version__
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
    from .verification.montecarlo import run_batch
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
    from .laws import get_law
    from .verification.montecarlo import _r, sample_poses, statistics
    q0s, acc = sample_poses(law, n, seed, reference, **params)
    items = [(law, q0s[i:i + chunk].tolist(), reference, params) for i in range(0, len(q0s), chunk)]
    t0 = time.perf_counter()
    parts, where = _map(_certify_chunk, items, scheduler, workers, serial, 1, processes)
    cat = np.concatenate
    res = {"reached": cat([p["reached"] for p in parts]), "time_to_goal": cat([p["time_to_goal"] for p in parts]),
           "final_error": cat([p["final_error"] for p in parts]), "status": cat([p["status"] for p in parts]),
           "min_margin": {k: cat([p["min_margin"][k] for p in parts]) for k in parts[0]["min_margin"]},
           "violated": {k: cat([p["violated"][k] for p in parts]) for k in parts[0]["violated"]}}
    bins = np.linspace(0.0, get_law(law).t_final[reference or "none"], 31)
    out = statistics(res, q0s, bins)
    out.update({"law": law, "reference": reference, "seed": seed, "acceptance": _r(acc)})
    out["dask"] = {**where, "wall_s": round(time.perf_counter() - t0, 3), "chunks": len(items)}
    return out
