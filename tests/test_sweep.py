"""Sweeps (pputils.beyond.sweep, `python -m pputils sweep`): a local Dask cluster gives the serial result."""
import json

import numpy as np
import pytest

from pputils import cli
from pputils.beyond import sweep

SPEC = {"cases": [{"law": "3.9"}, {"law": "4.20", "reference": "oscillator"}],
        "grid": {"speed_scale": [None, 0.5], "delay": [0.0, 0.02], "k1": [1.0, 2.0]},
        "starts": {"n": 3, "seed": 5}, "robot": {"control_period": 0.01, "noise_xy": 0.002, "noise_theta": 0.002},
        "t_final": 1.5, "goal_tol": 0.01, "chunk": 2, "study": "test"}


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
    # 2 cases x 2 values of k1 (law parameter) x 4 robot combinations in chunks of 2
    assert len(tasks) == 2 * 2 * 2
    assert [t["index"] for t in tasks] == list(range(len(tasks)))
    assert len({t["seed"] for t in tasks}) == len(tasks)


@pytest.mark.slow
def test_local_cluster_equals_serial():
    serial, m1 = sweep.run_sweep(SPEC, serial=True)
    dask, m2 = sweep.run_sweep(SPEC, workers=2, processes=False)
    assert m2["mode"] == "local" and m2["workers"] == 2
    assert m1["n_rows"] == 2 * 2 * 4 * 3
    _equal(serial, dask)
    # the noise and the delay do change the runs (the comparison is not trivially between constants)
    assert len(set(np.round(serial["rel_margin"], 12))) > 4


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
    """pputils.beyond.sweep.certify (chunks on a local cluster) gives the serial certification exactly."""
    from pputils.verification import montecarlo as mc
    serial = mc.certify("3.16c", 24, 3)
    dask = sweep.certify("3.16c", 24, 3, chunk=8, workers=2, processes=False)
    info = dask.pop("dask")
    assert info["chunks"] == 3 and info["workers"] == 2
    assert dask == serial
