"""Compute the Monte Carlo certification once and store it in book/data/montecarlo.json.

The Monte Carlo page (book/appendix_montecarlo.ipynb) only loads and displays this file;
tests/test_montecarlo.py re-runs a smaller seeded sample against it. Everything is seeded,
so a re-run on the same software gives the same file.

Usage::

    python scripts/montecarlo.py                 # everything (takes tens of minutes on 2 cores)
    python scripts/montecarlo.py --part 0/2      # half of the work, written to a part file
    python scripts/montecarlo.py --merge 2       # merge the part files into montecarlo.json
    python scripts/montecarlo.py --only poses:3.16 gains:4.17/heating   # recompute some entries
    python scripts/montecarlo.py --scheduler tcp://HOST:8786   # the certifications' tasks on a Dask cluster
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from pputils.verification import montecarlo as mc

OUT = Path(__file__).resolve().parents[1] / "book" / "data" / "montecarlo.json"
N_POSES = 10_000          # per bounded law and reference
N_DRAWS, PER_DRAW = 50, 20  # random-gain study: 50 parameter draws x 20 poses
N_DRAWS_DFL, PER_DRAW_DFL = 8, 10  # (2.19) is stiff for some gains (minutes per draw): a smaller study
N_GRID = 21               # time-to-goal maps: N_GRID x N_GRID positions per heading
SEED = 2013


def jobs() -> list[tuple]:
    out = [("poses", k, r, SEED + i) for i, (k, r) in enumerate(mc.BOUNDED)]
    out += [("gains", k, r, SEED + 100 + i) for i, (k, r) in enumerate(mc.BOUNDED)]
    out += [("map", k, None, 0) for k in mc.POLAR]
    return out


def run(job: tuple, scheduler: str | None = None) -> dict:
    kind, key, ref, seed = job
    t0 = time.time()
    if kind == "poses":
        res = mc.certify(key, N_POSES, seed, ref, scheduler=scheduler)
    elif kind == "gains":
        n_draws, per_draw = (N_DRAWS_DFL, PER_DRAW_DFL) if key == "2.19" else (N_DRAWS, PER_DRAW)
        res = mc.gain_study(key, ref, n_draws, per_draw, seed)
    else:
        res = mc.time_to_goal_map(key, N_GRID)
    print(f"{kind:5s} {key:6s} {ref or '':10s} {time.time() - t0:7.1f} s", flush=True)
    return {"kind": kind, "key": key, "reference": ref, "result": res}


def assemble(items: list[dict]) -> dict:
    data = {"settings": {"n_poses": N_POSES, "n_draws": N_DRAWS, "poses_per_draw": PER_DRAW, "n_grid": N_GRID,
                         "n_draws_dfl": N_DRAWS_DFL, "poses_per_draw_dfl": PER_DRAW_DFL,
                         "seed": SEED, "box": 2.0, "goal_tol": 0.01},
            "poses": {}, "gains": {}, "maps": {}}
    for it in sorted(items, key=lambda d: (d["kind"], d["key"], d["reference"] or "")):
        name = it["key"] + (f"/{it['reference']}" if it["reference"] else "")
        data[{"poses": "poses", "gains": "gains", "map": "maps"}[it["kind"]]][name] = it["result"]
    return data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", default="0/1", help="i/n: part i of n (n = 2: the DFL law (2.19) alone, then the rest)")
    ap.add_argument("--merge", type=int, default=0, help="merge n part files")
    ap.add_argument("--only", nargs="*", default=None, metavar="KIND:KEY[/REF]",
                    help="recompute only these jobs (e.g. poses:3.16 gains:4.17/heating) in the existing file")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="run the certifications' tasks on this Dask scheduler")
    a = ap.parse_args()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    if a.merge:
        items = []
        for i in range(a.merge):
            part = OUT.with_suffix(f".part{i}.json")
            items += json.loads(part.read_text())
            part.unlink()
        OUT.write_text(json.dumps(assemble(items), indent=1, sort_keys=True) + "\n")
        return
    if a.only:
        data = json.loads(OUT.read_text())
        for spec in a.only:
            kind, name = spec.split(":")
            job = next(j for j in jobs() if j[0] == kind and j[1] + (f"/{j[2]}" if j[2] else "") == name)
            data[{"poses": "poses", "gains": "gains", "map": "maps"}[kind]][name] = run(job, a.scheduler)["result"]
        OUT.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
        return
    i, n = (int(x) for x in a.part.split("/"))
    todo = jobs()
    if n == 2:   # (2.19) costs about as much as all the other laws together
        todo = [j for j in todo if (j[1] == "2.19") == (i == 0)]
    elif n > 2:
        todo = todo[i::n]
    items = []
    for j in todo:
        items.append(run(j, a.scheduler))
        if n > 1:   # keep what is done if the run is interrupted
            OUT.with_suffix(f".part{i}.json").write_text(json.dumps(items))
    if n == 1:
        OUT.write_text(json.dumps(assemble(items), indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
