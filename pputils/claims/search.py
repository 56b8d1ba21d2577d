"""Settings searches for the figures whose described behaviour the thesis' settings do not reproduce.

The thesis leaves some settings out (the oscillator's initial state, the bound on r at the
chapter-5 distance, the run length) or prints two versions (caption and text gains of
Figs 4.12-4.13). For each figure that does not behave as described, :data:`SEARCHES` states a
range for those settings and one criterion, the same for all: **the run reproduces the
described behaviour if its pose error settles below 0.01 within the run (the book's time to
goal exists) and no bound is crossed**. Each point of the grid is one run.

The grids take about half a minute in all, so they are precomputed:
``python -m pputils.claims.search`` writes ``book/data/settings_search.json``, which the book
reads (:func:`load`); ``tests/test_claims.py`` re-runs a few points and compares.
"""
from __future__ import annotations

import itertools
import json
import math
import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..data import FOLDER
from ..figures import measures as m

__all__ = ["Search", "SEARCHES", "run_point", "run_search", "run_all", "load", "DATA", "summary_rows", "table", "note"]

#: where the precomputed results live: the book's data folder (:data:`pputils.data.FOLDER`), never the cwd
DATA = str(FOLDER / "settings_search.json")

_XD0 = (-3.0, -2.5, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5)
_VD0 = (-1.0, -0.5, 0.0, 0.5, 1.0)


@dataclass(frozen=True)
class Search:
    """One search: the figure, what the thesis leaves open, the grid and how a point is run."""

    key: str
    figure: str
    description: str
    grid: dict
    kind: str                      # "sim" (pputils.simulate via the chapter-4 run) or "turtle"
    law: str | None = None
    reference: str | None = None
    fixed: dict = field(default_factory=dict)
    thesis: dict = field(default_factory=dict)   # the point of the figure itself (its settings), beside the grid

    def points(self) -> list[dict]:
        names = list(self.grid)
        return [dict(zip(names, values)) for values in itertools.product(*(self.grid[n] for n in names))]


SEARCHES: dict[str, Search] = {s.key: s for s in (
    Search("4.7", "Fig 4.7", "law (4.17) with the oscillator stops short of the goal: its initial state "
           "x_d(0), v_d(0) (not given by the thesis)", {"xd0": _XD0, "vd0": _VD0}, "sim", "4.17", "oscillator"),
    Search("4.10", "Fig 4.10", "law (4.20) with the slow oscillator creeps: its initial state x_d(0), v_d(0), "
           "and the run length", {"xd0": _XD0, "vd0": _VD0, "t_final": (60.0, 120.0)}, "sim", "4.20", "oscillator"),
    Search("4.12", "Fig 4.12", "law (4.23) with the heating function never settles: caption or text gains, "
           "run length", {"settings": ("caption", "text"), "t_final": (60.0, 120.0, 240.0)}, "sim", "4.23",
           "heating"),
    Search("4.13", "Fig 4.13", "law (4.23) with the oscillator stalls: caption or text gains, initial state "
           "x_d(0), v_d(0)", {"settings": ("caption", "text"), "xd0": _XD0, "vd0": _VD0}, "sim", "4.23", "oscillator"),
    Search("5.6", "Fig 5.6", "law (3.16) in turtlesim arrives with its heading off: the decay rates of the bounds "
           "on r and on gamma at the chapter-5 distance (the thesis gives them for chapter 3 only), printed or "
           "corrected law, 15 s", {"law": ("3.16", "3.16c"), "l_r": (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0),
                                    "l_g": (1.0, 2.0, 4.0, 8.0)}, "turtle", fixed={"t_final": 15.0},
           thesis={"law": "3.16"}),
)}


def run_point(search: "Search | str", point: dict) -> dict:
    """Run one grid point; returns the point with ``time_to_goal``, ``tail`` (largest pose error over the
    last 10 s), ``broken`` (a bound crossed or the run infeasible: the reason), ``ok`` (the criterion),
    ``peak_v``, ``peak_omega`` (largest |v| in m/s and |omega| in rad/s: what the setting asks of the robot)
    and, with the oscillator, ``residual``: the lateral error the run proves for all later time (m)."""
    s = SEARCHES[search] if isinstance(search, str) else search
    p = {**s.fixed, **point}
    broken, extra = "", {}
    try:
        if s.kind == "turtle":
            from ..figures import ros
            law = p.pop("law")
            log = ros.turtle_run(law, **p)
            t, err, v, w = log.t, log.error(), log.v, log.omega
            if log.bound_break is not None:
                broken = f"{log.bound_break[1]} bound at {log.bound_break[0]:.2f} s"
        else:
            from ..figures import time_varying as ftv
            from ..laws import TEXT_SETTINGS_4_23
            settings = p.pop("settings", None)
            base = dict(TEXT_SETTINGS_4_23[s.reference]) if settings == "text" else {}
            res = ftv.run(s.law, s.reference, **{**base, **p})
            t, err, v, w = res.t, res.goal_error, res.v, res.omega
            if s.reference == "oscillator":  # what the run proves for every later time (pputils.verification.reach)
                from ..verification.reach import residual
                extra["residual"] = residual(res)["bound"]
    except (ValueError, RuntimeError) as exc:  # infeasible start, bound crossed (BoundViolation), failure
        return {**point, "time_to_goal": None, "tail": None, "broken": f"{type(exc).__name__}", "ok": False}
    ttg = m.settling_time(t, err, m.GOAL_TOL)
    tail = m.tail_max(t, err)
    return {**point, "time_to_goal": ttg, "tail": float(tail), "broken": broken,
            "ok": bool(ttg is not None and not broken), "peak_v": float(np.max(np.abs(v))),
            "peak_omega": float(np.max(np.abs(w))), **extra}


def run_search(search: "Search | str") -> list[dict]:
    s = SEARCHES[search] if isinstance(search, str) else search
    return [run_point(s, pt) for pt in s.points()]


def run_all() -> dict:
    return {key: run_search(s) for key, s in SEARCHES.items()}


def load(path: str | None = None) -> dict:
    """The precomputed results: ``path``, by default :data:`DATA` (``book/data/settings_search.json``
    of the project, wherever the caller runs)."""
    path = path or DATA
    if not os.path.exists(path):
        raise FileNotFoundError(f"no precomputed settings search at {path}: run python -m pputils.claims.search")
    with open(path) as f:
        return json.load(f)


def _best(rows: list[dict]) -> dict | None:
    valid = [r for r in rows if r["tail"] is not None]
    return min(valid, key=lambda r: (not r["ok"], r["time_to_goal"] if r["ok"] else r["tail"])) if valid else None


def _point_text(r: dict) -> str:
    keys = [k for k in r if k not in ("time_to_goal", "tail", "broken", "ok", "residual", "peak_v", "peak_omega")]
    return ", ".join(f"{k} = {r[k]:g}" if isinstance(r[k], float) else f"{k} = {r[k]}" for k in keys)


def _peaks(r: dict) -> str:
    return f"|v| {r['peak_v']:.3g} m/s, |omega| {r['peak_omega']:.3g} rad/s"


def summary_rows(results: dict | None = None, keys=None) -> list[dict]:
    """One row per search (or per search in ``keys``): range, number of points, how many reproduce the
    thesis, the best point, and the peak inputs of the best point beside those of the figure's own
    settings (run here: a few runs), so that a setting that needs far larger inputs shows it."""
    results = load() if results is None else results
    rows = []
    for key, s in SEARCHES.items():
        if keys is not None and key not in keys:
            continue
        pts = results[key]
        good = [r for r in pts if r["ok"]]
        best = _best(pts)
        grid = "; ".join(f"{k} in {{{', '.join(f'{v:g}' if isinstance(v, float) else str(v) for v in vals)}}}"
                         for k, vals in s.grid.items())
        if best is None:
            outcome = "every point infeasible"
        elif best["ok"]:
            outcome = f"settles at {best['time_to_goal']:.1f} s with {_point_text(best)}"
        else:
            outcome = f"none settles; smallest last-10-s error {best['tail']:.3g} at {_point_text(best)}"
        own = run_point(s, dict(s.thesis))
        peaks = "" if best is None else f"best: {_peaks(best)}; the figure's settings: {_peaks(own)}"
        rows.append({"figure": s.figure, "what is searched": s.description, "range": grid,
                     "points": str(len(pts)), "reproduce": str(len(good)), "best": outcome, "peak inputs": peaks})
    return rows


def note(key: str, results: dict | None = None) -> str:
    """One sentence for the ledger: how many settings of the search ``key`` reproduce the figure, and what
    the fastest of them asks of the robot (peak inputs)."""
    pts = (load() if results is None else results)[key]
    good = [r for r in pts if r["ok"]]
    head = f"settings search of {SEARCHES[key].figure}: {len(good)} of {len(pts)} settings settle"
    if not good:
        return head
    best = _best(pts)   # the fastest that settles
    return f"{head}, the fastest ({_point_text(best)}) in {best['time_to_goal']:.1f} s with peak {_peaks(best)}"


def table(results: dict | None = None, keys=None):
    """:func:`summary_rows` as a table that displays as HTML and as text."""
    from ..figures.tables import Table
    rows = summary_rows(results, keys)
    return Table.from_rows(rows, list(rows[0]))


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.floating):
        return float(v)
    return v


def main() -> None:  # pragma: no cover - the precomputation script
    results = run_all()
    results = {k: [{kk: _clean(vv) for kk, vv in r.items()} for r in rows] for k, rows in results.items()}
    with open(DATA, "w") as f:
        json.dump(results, f, indent=1, sort_keys=False)
        f.write("\n")
    for row in summary_rows(results):
        print(f"{row['figure']}: {row['reproduce']} of {row['points']} reproduce; {row['best']}")


if __name__ == "__main__":  # pragma: no cover
    main()
