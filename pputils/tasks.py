"""The task path of the sweeps and the Monte Carlo certification: a list of tasks run serially or on Dask.

Not part of the core (``import pputils`` does not import it): Dask (``dask.distributed``) is
imported only when a cluster is used, tqdm only for a progress bar on a terminal. The results
come back in the order of the tasks whatever order they ran in, so a run on a cluster gives
the serial result when each task's result depends on the task alone.
"""
from __future__ import annotations

__all__ = ["run_tasks", "progress_bar", "WORKER_CONFIG", "WORKER_ENV"]

#: Dask settings of the cluster :func:`run_tasks` starts. Dask's defaults wake each worker's
#: event loop every 10 to 100 ms (stack profiler, tick, memory and system monitors); on a short
#: numpy loop those wake-ups cost the task thread about a sixth of its time (``bench/sweep.py``).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.tick.interval": "1s",
                 "distributed.admin.system-monitor.interval": "5s", "distributed.worker.memory.monitor-interval": "1s"}
#: The same as environment variables, for a ``dask scheduler`` and ``dask worker`` you start yourself.
WORKER_ENV = {"DASK_" + k.upper().replace(".", "__").replace("-", "_"): str(v) for k, v in WORKER_CONFIG.items()}


def progress_bar(total: int, desc: str, show: bool | None):
    """A tqdm bar on stderr when it is a terminal (``show=None``), else a no-op with the same ``update``.

    Parameters
    ----------
    total : int
        Number of steps (tasks) of the bar.
    desc : str
        Its label.
    show : bool or None
        Show it (True), not (False), or when stderr is a terminal (None).
    """
    import sys
    if show is None:
        show = sys.stderr.isatty()
    if not show:
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="task", file=sys.stderr, leave=False)


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def run_tasks(fn, items: list, scheduler: str | None = None, workers: int | None = None, serial: bool = False,
              threads_per_worker: int = 1, processes: bool = True, done=None, progress: bool | None = None,
              desc: str = "tasks") -> tuple[list, dict]:
    """``[fn(item) for item in items]``, in this process (``serial``) or on Dask; and where it ran.

    The task path shared by the sweeps and the Monte Carlo certification.

    Parameters
    ----------
    fn : callable
        Run on each item (picklable, as the items).
    items : list
        The tasks.
    scheduler : str, optional
        Address of a running Dask scheduler; default (unless ``serial``): a
        ``distributed.LocalCluster`` on loopback (worker processes over tcp on 127.0.0.1, or
        threads in this process with ``processes=False``), closed after.
    workers, threads_per_worker, processes : optional
        Of the local cluster (default 2 workers of 1 thread).
    serial : bool
        Run in this process, one item after the other.
    done : callable, optional
        Called as ``done(k, result)`` as soon as item ``k`` finishes (in this process).
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    desc : str
        Label of the progress bar.

    Returns
    -------
    results : list
        ``fn(item)`` for each item, in the order of ``items``.
    where : dict
        ``mode`` (serial, local, scheduler) and ``workers``.

    A worker that dies mid-task has its task run again on another (Dask retries it); an
    interrupt (Ctrl-C) cancels what is in flight, and the items already done have been passed
    to ``done``.
    """
    bar = progress_bar(len(items), desc, progress)
    out: list = [None] * len(items)
    try:
        if serial:
            for k, it in enumerate(items):
                out[k] = fn(it)
                if done is not None:
                    done(k, out[k])
                bar.update()
            return out, {"mode": "serial", "workers": 1}
        from dask.distributed import Client, LocalCluster, as_completed  # only here: not a core dependency
        cluster = None
        if scheduler is None:
            import dask
            net = {"host": "127.0.0.1"} if processes else {}
            with dask.config.set(WORKER_CONFIG):
                cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=threads_per_worker,
                                       processes=processes, dashboard_address=None, **net)
            client = Client(cluster)
        else:
            client = Client(scheduler)
        try:
            n_workers = len(client.scheduler_info()["workers"])
            futures = client.map(fn, items, pure=False)  # a dead worker's task is run again by the scheduler
            index = {f.key: k for k, f in enumerate(futures)}
            for fut, res in as_completed(futures, with_results=True):
                k = index[fut.key]
                out[k] = res
                if done is not None:
                    done(k, res)
                bar.update()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return out, {"mode": "local" if scheduler is None else "scheduler", "workers": n_workers}
    finally:
        bar.close()
