"""The comparison table of chapter 6: every law of :data:`pputils.LAWS` at its thesis settings.

Each law is simulated from the same initial pose with its default parameters (the
settings of its thesis figure) and its default simulated time; the chapter-4 laws are
run with both desired-velocity generators. :func:`metrics` reduces a run to a few
numbers; :func:`comparison_table` prints them as a fixed-width, rounded text table.
"""
from __future__ import annotations

import numpy as np

from . import plotting
from .measures import reversals
from ..registry import LAWS
from ..simulation import SimulationError, SimulationResult, simulate

__all__ = ["metrics", "compare_all", "comparison_table", "COLUMNS"]

COLUMNS = ["law", "reference", "status", "time to goal [s]", "path length [m]", "effort", "peak |v|",
           "peak |omega|", "reversals", "smallest margin"]


def metrics(res: SimulationResult, tol: float = 0.01) -> dict:
    """Time to the goal (pose error < tol), path length, control effort integral of (v^2 + omega^2) dt,
    peak |v| and |omega|, number of direction reversals and the smallest bound margin (None if unbounded)."""
    ttg = res.time_to_goal(tol)
    margins = res.margins()
    return {
        "time_to_goal": ttg,
        "t_end": float(res.t[-1]),
        "status": res.status,
        "path_length": float(np.sum(np.hypot(np.diff(res.x), np.diff(res.y)))),
        "effort": float(np.trapezoid(res.v**2 + res.omega**2, res.t)),
        "peak_v": float(np.max(np.abs(res.v))),
        "peak_omega": float(np.max(np.abs(res.omega))),
        "reversals": reversals(res.v),
        "margin": min((m["margin"] for m in margins.values()), default=None),
        "margin_name": min(margins, key=lambda k: margins[k]["margin"]) if margins else None,
    }


def compare_all(q0=(-1.0, -1.0, 0.0), tol: float = 0.01) -> list[dict]:
    """One row per law (and generator, for the chapter-4 laws), in the order of :data:`LAWS`."""
    rows = []
    for key, law in LAWS.items():
        refs = tuple(None if r == "none" else r for r in law.references)
        for ref in refs:
            row = {"law": key, "reference": ref or "-"}
            try:
                row.update(metrics(simulate(key, q0, reference=ref), tol))
            except (ValueError, SimulationError) as exc:
                row.update({"status": f"failed: {type(exc).__name__}", "error": str(exc)})
            rows.append(row)
    return rows


def _fmt(x, digits: int = 3) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def comparison_table(rows: list[dict], tol: float = 0.01) -> str:
    """The rows of :func:`compare_all` as a rounded text table."""
    out = []
    for r in rows:
        if "path_length" not in r:
            out.append({"law": r["law"], "reference": r["reference"], "status": r["status"]})
            continue
        ttg = r["time_to_goal"]
        out.append({
            "law": r["law"], "reference": r["reference"], "status": r["status"],
            "time to goal [s]": f"{ttg:.2f}" if ttg is not None else f"> {r['t_end']:.0f}",
            "path length [m]": f"{r['path_length']:.2f}",
            "effort": _fmt(r["effort"]),
            "peak |v|": _fmt(r["peak_v"]),
            "peak |omega|": _fmt(r["peak_omega"]),
            "reversals": str(r["reversals"]),
            "smallest margin": "-" if r["margin"] is None else f"{r['margin']:.3g} ({r['margin_name']})",
        })
    return plotting.table(out, COLUMNS)
