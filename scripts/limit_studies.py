"""Precompute the limit studies of the part "Beyond the thesis" into book/data/limits.parquet.

    .venv/bin/python scripts/limit_studies.py                 # local Dask cluster, 2 workers
    .venv/bin/python scripts/limit_studies.py --serial        # one process
    .venv/bin/python scripts/limit_studies.py --scheduler tcp://HOST:8786

The sweeps are pputils.beyond.limit_studies.specs(); every row holds its settings, the file's
metadata the specs. tests/test_robot.py recomputes one task and compares.
"""
from __future__ import annotations

import argparse
import json
import os

from pputils.beyond import limit_studies as ls
from pputils.beyond import sweep

OUT = os.path.join(os.path.dirname(__file__), "..", "book", "data", "limits.parquet")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheduler")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--serial", action="store_true")
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args()
    specs = ls.specs()
    parts, metas = [], []
    cluster = None
    scheduler = args.scheduler
    if scheduler is None and not args.serial:  # one local cluster for every sweep
        from dask.distributed import LocalCluster
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0")
        scheduler = cluster.scheduler_address
    for spec in specs:
        table, meta = sweep.run_sweep(spec, scheduler=scheduler, serial=args.serial)
        print(f"{spec['study']}: {meta['n_tasks']} tasks, {meta['n_rows']} rows, {meta['wall_s']:.1f} s on "
              f"{meta['workers']} worker(s)", flush=True)
        parts.append(table)
        metas.append(meta)
    if cluster is not None:
        cluster.close()
    table = sweep._concat(parts)
    meta = {"studies": [m["spec"] for m in metas], "n_rows": len(table["task"]), "versions": metas[0]["versions"],
            "wall_s": [m["wall_s"] for m in metas], "workers": metas[0]["workers"]}
    sweep.write_parquet(table, meta, args.out)
    print(json.dumps({"rows": meta["n_rows"], "wall_s": round(sum(meta["wall_s"]), 1)}))


if __name__ == "__main__":
    main()
