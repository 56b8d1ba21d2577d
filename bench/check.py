"""Benchmark of issue 26: :func:`pputils.verification.check.check` of a wrapped (3.16c) with its bounds,
at the default sample sizes. ``python -m bench.check`` (target <= 10 s on the 2-core machine).

The wrapped law is what a student writes: ``custom_law`` around ``pputils.laws.law_3_16c`` with its V,
claimed V' and bounds, the thesis defaults and a fixed rho0_r = 3 m (a custom law's parameters are
plain numbers; 3 m > 2 sqrt(2) m keeps every start of the sampler's box inside the envelope).
"""
from __future__ import annotations

import json
import os
import time

import pputils
from pputils import laws
from pputils.verification import check as chk

TARGET_S = 10.0


def wrapped_3_16c():
    """(3.16c) as a custom law with bounds, V and claim."""
    L = pputils.LAWS["3.16c"]
    params = {k: v for k, v in L.defaults["none"].items() if not callable(v)} | {"rho0_r": 3.0}
    return pputils.custom_law(laws.law_3_16c, params=params, lyapunov=laws.V_3_16, vdot_claim=laws.Vdot_3_16,
                              bounds=L.bounds, t_final=L.t_final["none"], key="3.16c wrapped")


def bench_check(repeats: int = 3) -> dict:
    """Wall-clock and CPU seconds of one check (median of ``repeats``), with the report's headline."""
    law = wrapped_3_16c()
    runs = []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        report = chk.check(law)
        runs.append((time.perf_counter() - w, time.process_time() - c))
    runs.sort()
    wall, cpu = runs[len(runs) // 2]
    return {"what": "check(wrapped 3.16c) at the defaults", "n_states": chk.N_STATES, "n_starts": chk.N_STARTS,
            "s": round(wall, 2), "cpu_s": round(cpu, 2), "target_s": TARGET_S, "repeats": repeats,
            "load_average_at_start": os.getloadavg()[0], "report": str(report)}


if __name__ == "__main__":
    print(json.dumps(bench_check(), indent=1))
