"""Integrator choice per law, by measurement: error against a tight reference vs. time.

For every law at its thesis settings (q0 = (-1, -1, 0)), :func:`pputils.simulate` is run
with each candidate (method, rtol) and compared with a reference run (DOP853,
rtol 1e-12, atol 1e-14). Metric: the largest difference of the world-frame pose
(|dx|, |dy|, |dtheta|) over the common output samples (dt = 0.01 s), called ``err``.
"""
from __future__ import annotations

import time

import numpy as np

import pputils

REFERENCE = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}
CANDIDATES = [("LSODA", 1e-6), ("LSODA", 1e-7), ("LSODA", 1e-8), ("LSODA", 1e-9), ("DOP853", 1e-6), ("DOP853", 1e-7),
              ("DOP853", 1e-8), ("DOP853", 1e-9), ("DOP853", 1e-10), ("RK45", 1e-8), ("Radau", 1e-8)]


def pose_error(a: pputils.SimulationResult, b: pputils.SimulationResult) -> float:
    n = min(a.t.size, b.t.size) - 1  # the last sample is the stop time, which may differ
    if n < 1:
        return float("nan")
    return float(max(np.max(np.abs(a.x[:n] - b.x[:n])), np.max(np.abs(a.y[:n] - b.y[:n])),
                     np.max(np.abs(a.theta[:n] - b.theta[:n]))))


#: CPU seconds of the last :func:`timed` call (median): unlike wall-clock time, not inflated
#: by other processes competing for the cores
LAST_CPU: list[float] = [float("nan")]


def interleaved(fns: dict, repeats: int) -> dict:
    """{name: (median wall s, median CPU s, last result)} of the callables ``fns``, called in turn,
    one call of each per round, ``repeats`` rounds: a change of load between rounds affects all alike."""
    times = {name: ([], []) for name in fns}
    out = {}
    for _ in range(repeats):
        for name, fn in fns.items():
            t0, c0 = time.perf_counter(), time.process_time()
            out[name] = fn()
            times[name][0].append(time.perf_counter() - t0)
            times[name][1].append(time.process_time() - c0)
    return {name: (float(np.median(w)), float(np.median(c)), out[name]) for name, (w, c) in times.items()}


def timed(fn, repeats: int) -> tuple[float, object]:
    """Median wall-clock seconds of ``repeats`` calls and the last result (CPU median in LAST_CPU)."""
    wall, LAST_CPU[0], out = interleaved({"fn": fn}, repeats)["fn"]
    return wall, out


def study(cases, repeats: int = 3, q0=(-1.0, -1.0, 0.0)) -> list[dict]:
    rows = []
    for key, ref in cases:
        tight = pputils.simulate(key, q0, reference=ref, **REFERENCE)
        for method, rtol in CANDIDATES:
            atol = rtol * 1e-2
            try:
                sec, res = timed(lambda: pputils.simulate(key, q0, reference=ref, method=method, rtol=rtol, atol=atol),
                                 repeats)
                err = pose_error(res, tight)
                rows.append({"law": key, "reference": ref, "method": method, "rtol": rtol, "atol": atol,
                             "ms": 1e3 * sec, "err": err, "nfev": res.nfev,
                             "t_end_diff": abs(float(res.t[-1] - tight.t[-1]))})
            except pputils.SimulationError as exc:
                rows.append({"law": key, "reference": ref, "method": method, "rtol": rtol, "atol": atol,
                             "ms": float("nan"), "err": float("nan"), "nfev": 0, "t_end_diff": float("nan"),
                             "error": str(exc)})
    return rows
