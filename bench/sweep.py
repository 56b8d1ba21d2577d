"""Sweep benchmark of issue 22, side by side in one run: ``python -m bench.sweep``.

One sweep (:data:`SPEC`, ~25-30 s serially on this 2-core machine) run three ways: serially in
this process, on a 2-worker ``distributed.LocalCluster`` (processes, one thread each, started
before the clock), and on an external ``dask scheduler`` + ``dask worker --nworkers 2
--nthreads 1`` on 127.0.0.1 (subprocesses). The rows must be identical. The per-task overhead
is the round trip of the same tasks through the same cluster with the work taken out (each
task returns its precomputed rows: scheduling, serialization both ways, the result back),
compared with a task's own time. Prints a table and JSON (``--out FILE`` writes the JSON).

Target: speed-up >= 1.7 on 2 workers, overhead < 5 % of a task's time. The machine may be
shared: the load averages are recorded, and beside the wall-clock speed-up the *CPU speed-up*
(serial CPU time over the busiest worker's CPU time during the sweep) is what two free
cores would give, and the *machine ceiling* (one task alone against the same task in two
processes at once) bounds what any 2-worker cluster can reach at that moment.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pputils.tasks import WORKER_CONFIG, WORKER_ENV
from pputils.beyond import sweep

#: 3.16c on the Pioneer's limits scaled 4 ways x 4 control delays x 160 starts: 2,560 runs in 8 tasks of 320
SPEC = {"study": "bench", "cases": [{"law": "3.16c"}],
        "grid": {"speed_scale": [None, 1.0, 0.5, 0.25], "delay": [0.0, 0.02, 0.05, 0.1]},
        "starts": {"n": 160, "seed": 7}, "robot": {"control_period": 0.01}}


def _same(a: dict, b: dict) -> bool:
    return list(a) == list(b) and all(
        np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=np.asarray(a[k]).dtype.kind == "f") for k in a)


def _echo(item):
    """A task with the work taken out: its payload in, its rows out."""
    _task, rows = item
    return rows


def _warm() -> None:
    """What a worker imports for its first task (pputils, numpy, scipy, the robot model)."""
    from pputils.beyond import sweep as _sweep  # noqa: F401


def _external(bindir: str, tmp: str):
    """Start ``dask scheduler`` and ``dask worker --nworkers 2 --nthreads 1`` on loopback; (address, processes)."""
    sched_file = os.path.join(tmp, "scheduler.json")
    dask = os.path.join(bindir, "dask")
    log = open(os.path.join(tmp, "dask.log"), "w")
    env = {**os.environ, **WORKER_ENV, "PYTHONPATH": os.path.dirname(os.path.dirname(os.path.abspath(__file__)))}  # bench importable
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", sched_file], stdout=log, stderr=log, env=env)]
    try:
        address = _address(sched_file)
        procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", sched_file, "--nworkers", "2",
                                       "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"],
                                      stdout=log, stderr=log, env=env))
        from dask.distributed import Client
        with Client(address) as c:
            c.wait_for_workers(2, timeout=300)
    except BaseException:
        for p in reversed(procs):
            p.terminate()
        raise
    return address, procs


def _address(sched_file: str, timeout: float = 300.0) -> str:
    """The address in a scheduler file, once the scheduler has written it whole."""
    t0 = time.perf_counter()
    while True:
        try:
            with open(sched_file) as fh:
                return json.load(fh)["address"]
        except (OSError, ValueError, KeyError):
            if time.perf_counter() - t0 > timeout:
                raise
            time.sleep(0.05)


def _ceiling(task: dict, alone_s: float) -> float:
    """The speed-up two processes can get on this machine now: 2 x (a task alone) / (two at once).

    On a machine shared with other work this is below 2, and no cluster can beat it.
    """
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_warm_task, [task, task]))  # imports and start-up before the clock
        t0 = time.perf_counter()
        list(pool.map(sweep.run_task, [task, task]))
        return 2 * alone_s / (time.perf_counter() - t0)


def _warm_task(task: dict) -> None:
    sweep.run_task({**task, "t_final": 0.1})


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def bench_sweep(spec: dict = SPEC) -> dict:
    """Run :data:`SPEC` serially, on a LocalCluster and on an external scheduler; times, speed-ups, overhead."""
    import dask
    from dask.distributed import LocalCluster
    tasks = sweep.expand(spec)
    out = {"spec": spec, "n_tasks": len(tasks), "n_rows": sum(len(t["starts"]) for t in tasks),
           "runs_per_task": [len(t["starts"]) for t in tasks], "load_at_start": _load()}
    # serial, timing every task
    times, rows = [], []
    t0, c0 = time.perf_counter(), time.process_time()
    for t in tasks:
        s = time.perf_counter()
        rows.append(sweep.run_task(t))
        times.append(time.perf_counter() - s)
    out["serial_s"], out["serial_cpu_s"] = time.perf_counter() - t0, time.process_time() - c0
    out["task_s"] = {"median": float(np.median(times)), "min": min(times), "max": max(times)}
    serial = sweep._concat(rows)
    from pputils.beyond.robot import run_work
    out["task_work"] = [run_work(6.0, 1e-3, len(t["starts"])) for t in tasks]  # 3.16c's horizon: 6 s at 1 ms
    out["pose_steps_per_s"] = sum(out["task_work"]) / sum(times)
    print(f"  serial            {out['serial_s']:7.2f} s  ({len(tasks)} tasks, median {out['task_s']['median']:.2f} s, "
          f"{out['pose_steps_per_s']:.3g} pose-steps/s)", flush=True)
    out["ceiling"] = _ceiling(tasks[0], out["task_s"]["median"])
    print(f"  machine ceiling   {out['ceiling']:.2f} (a task alone vs the same task in 2 processes at once)",
          flush=True)
    payload = [(t, r) for t, r in zip(tasks, rows)]
    with tempfile.TemporaryDirectory() as tmp:
        for t, r in zip(tasks, rows):  # the dataset as --out writes it: bytes per row on disk
            sweep.write_part(r, {"spec": spec}, os.path.join(tmp, "ds"), t["index"])
        size = sum(os.path.getsize(os.path.join(tmp, "ds", f)) for f in os.listdir(os.path.join(tmp, "ds")))
        out["parquet_bytes_per_row"] = size / out["n_rows"]
        out["parquet_bytes_per_part"] = size / len(tasks)
        for name in ("local", "external"):  # one cluster at a time: idle workers of the other take no CPU
            t0 = time.perf_counter()
            if name == "local":
                with dask.config.set(WORKER_CONFIG):  # as pputils.tasks does
                    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address=None)
                addr, procs = cluster.scheduler_address, []
            else:
                cluster = None
                addr, procs = _external(os.path.dirname(sys.executable), tmp)
            out[f"{name}_startup_s"] = time.perf_counter() - t0
            try:
                out[name] = _on_cluster(name, addr, spec, serial, out, payload)
            finally:
                if cluster is not None:
                    cluster.close()
                for p in reversed(procs):
                    p.terminate()
                    p.wait(timeout=30)
    out["load_at_end"] = _load()
    return out



def _on_cluster(name: str, addr: str, spec: dict, serial: dict, out: dict, payload: list) -> dict:
    """The sweep on the cluster at ``addr``: wall and worker CPU time, identical rows, per-task overhead."""
    from dask.distributed import Client
    with Client(addr) as c:  # imports paid once per worker before the clock (startup, not per task)
        t_imp = time.perf_counter()
        c.run(_warm)
        out[f"{name}_import_s"] = time.perf_counter() - t_imp
        cpu0 = c.run(time.process_time)
    t0 = time.perf_counter()
    table, meta = sweep.run_sweep(spec, scheduler=addr, progress=False)
    wall = time.perf_counter() - t0
    with Client(addr) as c:
        cpu1 = c.run(time.process_time)
    cpu = [cpu1[w] - cpu0[w] for w in cpu0]
    # the speed-up two free cores would give: serial CPU over the busiest worker's CPU
    res = {"s": wall, "workers": meta["workers"], "speedup": out["serial_s"] / wall,
           "worker_cpu_s": cpu, "cpu_speedup": out["serial_cpu_s"] / max(cpu),
           "identical": _same(table, serial), "load_after": _load()}
    with Client(addr) as c:  # the same tasks with the work taken out
        n = len(payload)
        t0 = time.perf_counter()
        for _ in range(5):
            c.gather(c.map(_echo, payload, pure=False))
        per = (time.perf_counter() - t0) / (5 * n)
    res["overhead_ms_per_task"] = 1e3 * per
    res["overhead_fraction"] = per / out["task_s"]["median"]
    print(f"  {name:9s} 2 wkrs  {wall:7.2f} s  speed-up {res['speedup']:.2f}  identical "
          f"{res['identical']}  CPU speed-up {res['cpu_speedup']:.2f}  overhead {1e3 * per:.1f} ms/task "
          f"({100 * res['overhead_fraction']:.2f} % of a task)", flush=True)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.sweep", description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the JSON here")
    args = ap.parse_args(argv)
    res = bench_sweep()
    text = json.dumps(res, indent=1)
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text + "\n")
    return 0 if all(res[k]["identical"] for k in ("local", "external")) else 1


if __name__ == "__main__":
    raise SystemExit(main())
