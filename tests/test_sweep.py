"""Sweeps (pputils.beyond.sweep, `python -m pputils sweep`): a local Dask cluster gives the serial result."""
import json

import numpy as np
import pytest

from pputils import cli
from pputils.beyond import sweep

SPEC = {"cases": [{"law": "3.9"}, {"law": "4.20", "reference": "oscillator"}],
        "grid": {"speed_scale": [None, 0.5], "delay": [0.0, 0.02], "k1": [1.0, 2.0]},
        "starts": {"n": 3, "seed": 5}, "robot": {"control_period": 0.01, "noise_xy": 0.002, "noise_theta": 0.002},
        "t_final": 1.5, "goal_tol": 0.01, "chunk": 6, "study": "test"}


def _equal(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert np.array_equal(x, y), k


def test_expand_covers_the_grid():
    tasks = sweep.expand(SPEC)
    # 2 cases x 2 values of k1 (law parameter) x 4 robot combinations x 3 starts, 6 runs per task
    assert [t["index"] for t in tasks] == list(range(len(tasks))) and len(tasks) == 2 * 2 * 4 * 3 // 6
    runs = [(t["case"], t["params"]["k1"], c, i) for t in tasks for c, i in zip(t["combos"], t["starts"])]
    assert len(runs) == len(set(runs)) == 2 * 2 * 4 * 3
    # the noise seed belongs to the start, not to the task
    seeds = {(i, s) for t in tasks for i, s in zip(t["starts"], t["seeds"])}
    assert len(seeds) == 3 and len({s for _, s in seeds}) == 3


def test_task_split_bounds_and_large_sweep_runs():
    """No task over the per-task budget, at least MIN_TASKS tasks when there are enough runs, and the sweep
    of the issue (2 laws x 6 combinations x 400 starts: one batch would be over MAX_WORK) is cut, not refused."""
    from pputils.beyond.robot import MAX_WORK, run_work
    spec = {"cases": [{"law": "3.16c"}, {"law": "4.20", "reference": "heating"}],
            "grid": {"speed_scale": [None, 1.0, 0.5], "delay": [0.0, 0.05]}, "starts": {"n": 400, "seed": 1},
            "robot": {"control_period": 0.01}, "t_final": 20}
    tasks = sweep.expand(spec)
    assert run_work(20, 1e-3, 2 * 6 * 400) > run_work(20, 1e-3, 6 * 400) > MAX_WORK
    assert len(tasks) >= sweep.MIN_TASKS
    assert sum(len(t["starts"]) for t in tasks) == 2 * 6 * 400
    assert max(run_work(20, 1e-3, len(t["starts"])) for t in tasks) <= MAX_WORK
    small = sweep.expand({**spec, "cases": spec["cases"][:1], "grid": {}, "starts": {"n": 400, "seed": 1}})
    assert [len(t["starts"]) for t in small] == [200, 200]  # not cut below MIN_RUNS, then evenly
    assert sweep.task_size(20, 1e-3, 10 ** 6) == MAX_WORK // 20000 - sweep.LOOP_WORK  # the budget binds
    assert sweep.task_size(20, 1e-3, 10 ** 6, chunk=7) == 7
    assert sweep.task_size(100, 1e-3, 10 ** 6) == 1  # one run over the budget is still one task
    with pytest.raises(ValueError, match="over its budget max_work"):
        sweep.expand({**spec, "max_work": 10 ** 8})


def test_rows_do_not_depend_on_the_task_split():
    """Noise, delay and limits on: cut into 1, 5 or the default runs per task, the rows are the same."""
    spec = {**SPEC, "cases": SPEC["cases"][1:], "grid": {"speed_scale": [None, 0.5], "delay": [0.0, 0.02],
                                                         "noise": [0.0, 0.003]},
            "robot": {"control_period": 0.01}, "starts": {"n": 2, "seed": 5}, "t_final": 0.5}
    ref, meta = sweep.run_sweep({k: v for k, v in spec.items() if k != "chunk"}, serial=True)
    assert meta["n_tasks"] == 1
    for chunk in (1, 7):
        table, meta = sweep.run_sweep({**spec, "chunk": chunk}, serial=True)
        assert meta["n_tasks"] == -(-16 // chunk)  # (7: chunks of 5 or 6 runs)
        _equal({k: v for k, v in table.items() if k != "task"}, {k: v for k, v in ref.items() if k != "task"})
    # without the speed limit no two runs end alike (delay, noise; with it the wheels saturate early on)
    assert len(set(np.round(ref["final_error"][:8], 12))) == 8 and ref["noise"][2] == 0.003


@pytest.mark.slow
def test_local_cluster_equals_serial():
    serial, m1 = sweep.run_sweep(SPEC, serial=True)
    dask, m2 = sweep.run_sweep(SPEC, workers=2, processes=False)
    assert m2["mode"] == "local" and m2["workers"] == 2
    assert m1["n_rows"] == 2 * 2 * 4 * 3
    _equal(serial, dask)
    # the noise and the delay do change the runs (the comparison is not trivially between constants)
    assert len(set(np.round(serial["rel_margin"], 12))) > 4


def _setting(name: str):
    import dask
    return dask.config.get(name)


@pytest.mark.slow
def test_the_local_cluster_workers_run_without_dask_monitors():
    """The worker processes :func:`run_tasks` starts get WORKER_CONFIG (their 10-100 ms monitors
    cost a task a sixth of its time on 2 cores, bench/sweep.py); WORKER_ENV says the same to a
    ``dask worker`` started by hand."""
    import os
    import subprocess
    import sys

    from pputils.tasks import WORKER_CONFIG, WORKER_ENV, run_tasks
    seen, where = run_tasks(_setting, list(WORKER_CONFIG), workers=1)
    assert where["mode"] == "local" and seen == list(WORKER_CONFIG.values())
    code = "import dask, json; print(json.dumps([dask.config.get(k) for k in %r]))" % list(WORKER_CONFIG)
    env = {**os.environ, **WORKER_ENV}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == list(WORKER_CONFIG.values())


def test_parquet_roundtrip(tmp_path):
    table, meta = sweep.run_sweep(SPEC, serial=True)
    path = tmp_path / "s.parquet"
    sweep.write_parquet(table, meta, str(path))
    cols, meta2 = sweep.read_parquet(str(path))
    assert meta2["spec"] == json.loads(json.dumps(SPEC))
    assert "wall_s" not in meta2  # stable file: no wall time
    for k in table:
        x = np.asarray(table[k])
        np.testing.assert_array_equal(cols[k], x) if x.dtype.kind != "f" else \
            np.testing.assert_array_equal(cols[k].astype(float), x)


def test_bad_specs():
    with pytest.raises(ValueError, match="cases"):
        sweep.expand({"grid": {}})
    with pytest.raises(ValueError, match="unknown sweep spec key"):
        sweep.expand({"cases": [{"law": "3.9"}], "grdi": {}})
    with pytest.raises(ValueError, match="robot attribute"):
        sweep.expand({"cases": [{"law": "3.9"}], "robot": {"wheels": 2}})
    with pytest.raises(ValueError, match="grid values"):
        sweep.expand({"cases": [{"law": "3.9"}], "grid": {"delay": []}})


def test_cli_sweep_with_scheduler(tmp_path, capsys):
    """`python -m pputils sweep --scheduler ADDRESS` against a running (in-process) scheduler."""
    from dask.distributed import LocalCluster
    out1, out2 = tmp_path / "a.parquet", tmp_path / "b.parquet"
    args = ["sweep", "--law", "3.9", "--grid", "speed_scale=none,0.5", "--robot", "control_period=0.01",
            "--starts", "2", "--seed", "1", "--t-final", "1"]
    assert cli.main(args + ["--out", str(out1), "--serial"]) == 0
    with LocalCluster(n_workers=1, processes=False, threads_per_worker=1, dashboard_address="127.0.0.1:0") as cluster:
        assert cli.main(args + ["--out", str(out2), "--scheduler", cluster.scheduler_address]) == 0
    printed = capsys.readouterr().out
    assert '"mode": "scheduler"' in printed
    a, ma = sweep.read_parquet(str(out1))
    b, mb = sweep.read_parquet(str(out2))
    _equal(a, b)
    assert ma == mb
    assert cli.main(["sweep", "--out", str(out1)]) == 2  # neither --spec nor --law


@pytest.mark.slow
def test_montecarlo_certification_on_dask_equals_serial():
    """pputils.verification.montecarlo.certify: tasks of 8 poses on a local cluster give the serial certification."""
    from pputils.verification import montecarlo as mc
    serial = mc.certify("3.16c", 24, 3)
    assert mc.certify("3.16c", 24, 3, chunk=8, workers=2) == serial


SMALL = {"cases": [{"law": "3.9"}], "grid": {"delay": [0.0, 0.02]}, "starts": {"n": 4, "seed": 2},
         "robot": {"control_period": 0.01, "noise_xy": 0.002}, "t_final": 0.5, "chunk": 2, "study": "small"}


def test_interrupted_sweep_resumes_from_its_parts(tmp_path, monkeypatch):
    """Ctrl-C after two tasks keeps their parts; the same call runs only the other two; same rows as one run."""
    ref, _ = sweep.run_sweep(SMALL, serial=True)
    out, calls = str(tmp_path / "ds"), []
    real = sweep.run_task

    def interrupted(task):
        calls.append(task["index"])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(task)
    monkeypatch.setattr(sweep, "run_task", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(SMALL, serial=True, out=out)
    assert sorted(p.name for p in (tmp_path / "ds").iterdir()) == ["part-000000.parquet", "part-000001.parquet"]
    calls.clear()
    table, meta = sweep.run_sweep(SMALL, serial=True, out=out)
    assert calls == [2, 3] and meta["n_resumed"] == 2 and meta["n_tasks"] == 4
    _equal(table, ref)
    cols, stored = sweep.read_parquet(out)
    _equal({k: list(v) for k, v in cols.items()}, ref)
    assert stored["spec"] == SMALL and stored["n_tasks"] == 4 and "pputils" in stored["versions"]
    # a changed spec is refused before anything runs; a raised budget is not a change
    calls.clear()
    with pytest.raises(ValueError, match="another sweep spec"):
        sweep.run_sweep({**SMALL, "t_final": 0.6}, serial=True, out=out)
    assert sweep.run_sweep({**SMALL, "max_work": 10 ** 9}, serial=True, out=out)[1]["n_resumed"] == 4
    assert calls == []


def test_cli_sweep_resume_and_refusal(tmp_path, capsys):
    """The JSON on stdout counts the resumed tasks; another spec on the same --out is a one-line error."""
    out = str(tmp_path / "ds")
    args = ["sweep", "--law", "3.9", "--grid", "delay=0,0.02", "--robot", "control_period=0.01", "--starts", "2",
            "--t-final", "0.3", "--serial", "--out", out]
    assert cli.main(args) == 0 and cli.main(args) == 0
    printed = capsys.readouterr()
    first, second = (json.loads("{" + part) for part in printed.out.split("{")[1:])
    assert first["n_resumed"] == 0 and second["n_resumed"] == second["n_tasks"] == first["n_tasks"]
    assert printed.err == ""  # no progress bar when stderr is not a terminal
    assert cli.main(args[:-4] + ["0.4", "--serial", "--out", out]) == 2
    assert "another sweep spec" in capsys.readouterr().err


def test_progress_bar_goes_to_stderr_only(capsys):
    """Forced on (as on a terminal), the bar is on stderr and the rows are unchanged; stdout stays empty."""
    spec = {**SMALL, "grid": {}, "starts": {"n": 2, "seed": 2}, "t_final": 0.2, "chunk": 1}
    quiet, _ = sweep.run_sweep(spec, serial=True)
    shown, _ = sweep.run_sweep(spec, serial=True, progress=True)
    out, err = capsys.readouterr()
    assert out == "" and "sweep:" in err and "0/2 [" in err
    _equal(quiet, shown)


@pytest.fixture
def loopback_cluster(tmp_path):
    """`dask scheduler` + `dask worker --nworkers 2 --nthreads 1` on 127.0.0.1 (subprocesses); yields the address."""
    import os
    import subprocess
    import sys
    import time
    dask, sched = os.path.join(os.path.dirname(sys.executable), "dask"), str(tmp_path / "scheduler.json")
    log = open(tmp_path / "dask.log", "w")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", sched], stdout=log, stderr=log)]
    try:
        for _ in range(6000):  # until the scheduler has written its file whole
            try:
                with open(sched) as fh:
                    address = json.load(fh)["address"]
                break
            except (OSError, ValueError):
                time.sleep(0.05)
        procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", sched, "--nworkers", "2", "--nthreads", "1",
                                       "--host", "127.0.0.1", "--no-dashboard"], stdout=log, stderr=log))
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait(timeout=60)


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_nothing(loopback_cluster, tmp_path):
    """Kill one of two workers while both run a task: Dask runs its task again elsewhere; rows = serial rows."""
    import os
    import signal
    import threading
    import time

    from dask.distributed import Client
    spec = {**SMALL, "grid": {"delay": [0.0, 0.02, 0.05]}, "t_final": 1.0, "chunk": 2}  # 6 tasks of ~0.5 s
    ref, _ = sweep.run_sweep(spec, serial=True)
    with Client(loopback_cluster) as client:
        client.wait_for_workers(2, timeout=120)
        pids = list(client.run(os.getpid).values())
    out, killed = tmp_path / "ds", []

    def kill_after_first_part():
        while not (out.exists() and any(out.glob("part-*.parquet"))):
            time.sleep(0.01)
        os.kill(pids[0], signal.SIGKILL)  # both workers are busy: 5 tasks are left
        killed.append(pids[0])
    threading.Thread(target=kill_after_first_part, daemon=True).start()
    table, meta = sweep.run_sweep(spec, scheduler=loopback_cluster, out=str(out))
    assert killed and meta["mode"] == "scheduler" and meta["n_tasks"] == 6
    _equal(table, ref)
    _equal({k: list(v) for k, v in sweep.read_parquet(str(out))[0].items()}, ref)
