"""Where the bounded laws' guarantees break on a robot with limits: the sweeps and their summaries.

Not part of the core (it reads Parquet through :mod:`pputils.beyond.sweep`). The sweeps are
defined by :func:`specs`; ``scripts/limit_studies.py`` runs them (on Dask) into
``book/data/limits.parquet``, and the book's part "Beyond the thesis" reads that file
through :func:`load`, :func:`scan` and :func:`grid`.

Setting of every run (our choice; the thesis has none): the controller runs at 100 Hz
(``control_period`` 0.01 s, as fast as the thesis' turtlesim node), the plant is
integrated with a 1 ms step, and the controller stops once its measured goal error is
below ``GOAL_TOL`` = 0.01 (1 cm + 0.01 rad). Bounds are judged on the true pose until then.
Starts: :data:`N_STARTS` seeded feasible poses per law in the square [-2, 2] m x [-2, 2] m
with any heading (:func:`pputils.verification.montecarlo.sample_poses`).
"""
from __future__ import annotations

import math

import numpy as np

from ..laws import TEXT_SETTINGS_4_23

__all__ = ["CASES", "LEVELS", "MAP", "DESIGN", "specs", "load", "scan", "grid", "break_points", "design_table"]

#: the bounded laws studied: (law, reference)
CASES = [("3.5", None), ("3.9", None), ("3.13c", None), ("3.16", None), ("3.16c", None),
         ("4.20", "heating"), ("4.20", "oscillator"), ("4.23", "heating"), ("4.23", "oscillator")]
N_STARTS = 32
SEED = 2026
GOAL_TOL = 0.01
CONTROL_PERIOD = 0.01
#: simulated time of the chapter-4 laws (the polar laws keep their defaults)
T_FINAL_TV = 30.0

#: levels of each one-limit scan, from mild to severe (None = no limit)
LEVELS = {
    "speed_scale": [None, 4.0, 2.0, 1.0, 0.5, 0.25],       # x the Pioneer 3-DX limits (1.2 m/s, 300 deg/s)
    "noise": [0.0, 0.001, 0.003, 0.01, 0.03, 0.1],         # sigma of x, y (m) and of theta (rad)
    "delay": [0.0, 0.01, 0.02, 0.05, 0.1, 0.2],            # s
}
#: the two-limit map: speed scale x delay
MAP = {"speed_scale": [None, 2.0, 1.0, 0.5, 0.25], "delay": [0.0, 0.02, 0.05, 0.1, 0.2]}

#: re-tuned settings a designer might pick so that the wheel demand stays within the Pioneer's
#: limits (candidates, tried in order by ``scripts/limit_studies.py``; see :func:`designer_choice`)
DESIGN = {
    ("3.5", None): [{"k2": 2.0, "l": 0.5, "rho_inf": 0.05}, {"k1": 0.01, "k2": 1.0, "l": 0.3, "rho_inf": 0.1}],
    ("3.9", None): [{"k1": 0.3, "k2": 1.0}],
    ("3.13c", None): [{"k1": 0.3, "l": 0.5, "rho_inf": 0.3}],
    ("3.16", None): [{"k1": 0.3, "k2": 2.0, "l_g": 0.5, "rho_inf_g": 0.3, "l_r": 0.5, "rho_inf_r": 0.05},
                     {"k1": 0.2, "k2": 1.0, "l_g": 0.3, "rho_inf_g": 0.5, "l_r": 0.3, "rho_inf_r": 0.1}],
    ("3.16c", None): [{"k1": 0.3, "k2": 2.0, "l_g": 0.5, "rho_inf_g": 0.3, "l_r": 0.5, "rho_inf_r": 0.05},
                      {"k1": 0.2, "k2": 1.0, "l_g": 0.3, "rho_inf_g": 0.5, "l_r": 0.3, "rho_inf_r": 0.1}],
    ("4.20", "heating"): [{"k1": 0.5, "k2": 2.0}],
    ("4.20", "oscillator"): [{"k1": 1.0, "k2": 1.5}],
    ("4.23", "heating"): [dict(TEXT_SETTINGS_4_23["heating"]), {"k1": 1.0, "k2": 5.0, "k3": 0.2, "k4": 0.3, "l": 1.0}],
    ("4.23", "oscillator"): [{"k1": 2.0, "k2": 5.0, "k3": 0.4}, {"k1": 1.0, "k2": 3.0, "k3": 0.4, "l": 1.0}],
}


#: delays of the design sweeps (s) and their simulated time
DESIGN_DELAYS = [0.0, 0.05, 0.1]
DESIGN_T_FINAL = 30.0


def _case(law: str, reference: str | None, params: dict | None = None) -> dict:
    c = {"law": law}
    if reference:
        c["reference"] = reference
    if params:
        c["params"] = dict(params)
    return c


def _base(study: str, cases: list[dict], grid: dict, t_final=None) -> dict:
    spec = {"study": study, "cases": cases, "grid": grid,
            "starts": {"n": N_STARTS, "seed": SEED, "box": 2.0},
            "robot": {"control_period": CONTROL_PERIOD}, "dt": 1e-3, "goal_tol": GOAL_TOL, "r_stop": 1e-3,
            "seed": SEED}
    if t_final is not None:
        spec["t_final"] = t_final
    return spec


def specs() -> list[dict]:
    """The sweeps of the study, per family (polar laws keep their t_final, ch. 4 laws run T_FINAL_TV s).

    Study names: ``speed_scale-polar``, ``noise-tv``, ``map-polar``, ... and ``design-polar``,
    ``design-tv``: every candidate of :data:`DESIGN` (one case each) without limits and with
    the Pioneer's, at the delays of :data:`DESIGN_DELAYS`, over DESIGN_T_FINAL s.
    """
    out = []
    for fam, t_final in (("polar", None), ("tv", T_FINAL_TV)):
        cases = [_case(law, ref) for law, ref in CASES if (ref is None) == (fam == "polar")]
        for name, levels in LEVELS.items():
            out.append(_base(f"{name}-{fam}", cases, {name: levels}, t_final))
        out.append(_base(f"map-{fam}", cases, dict(MAP), t_final))
        dcases = [_case(law, ref, cand) for law, ref in CASES if (ref is None) == (fam == "polar")
                  for cand in [{}] + DESIGN[(law, ref)]]
        out.append(_base(f"design-{fam}", dcases, {"speed_scale": [None, 1.0], "delay": DESIGN_DELAYS},
                         DESIGN_T_FINAL))
    return out


# ----------------------------------------------------------------------------- reading

def load(path: str | None = None):
    """(columns, metadata) of the study file, by default ``book/data/limits.parquet``."""
    from .. import data
    from .sweep import read_parquet
    return read_parquet(path or str(data.path("limits.parquet")))


def _label(law: str, reference: str) -> str:
    return f"{law} {reference}".strip()


def _rows(cols: dict, study_prefix: str, law: str, reference: str | None) -> np.ndarray:
    study = cols["study"].astype(str)
    return ((np.char.startswith(study, study_prefix)) & (cols["law"].astype(str) == law)
            & (cols["reference"].astype(str) == (reference or "")))


def _levels_equal(col: np.ndarray, level) -> np.ndarray:
    return np.isnan(col) if level is None else np.isclose(col, level)


def scan(cols: dict, name: str, law: str, reference: str | None = None, study: str | None = None) -> dict:
    """Per level of a one-limit scan: fraction of runs crossing a bound, smallest relative margin,
    median time to the goal (runs that reached it), fraction reaching the goal."""
    study = study or name
    rows = _rows(cols, study + "-", law, reference)
    col = cols[name].astype(float)
    out = {"level": [], "crossed": [], "min_rel_margin": [], "median_rel_margin": [], "median_ttg": [],
           "reached": [], "failed": [], "n": []}
    levels = LEVELS[name] if study == name else sorted({None if np.isnan(v) else float(v) for v in col[rows]},
                                                        key=lambda v: -math.inf if v is None else v)
    for level in levels:
        m = rows & _levels_equal(col, level)
        if not m.any():
            continue
        ttg = cols["time_to_goal"][m].astype(float)
        out["level"].append(level)
        out["n"].append(int(m.sum()))
        out["crossed"].append(float(np.mean(cols["crossed"][m])))
        out["failed"].append(float(np.mean(cols["failed"][m])))
        out["min_rel_margin"].append(float(np.min(cols["rel_margin"][m])))
        out["median_rel_margin"].append(float(np.median(cols["rel_margin"][m])))
        out["reached"].append(float(np.mean(np.isfinite(ttg))))
        out["median_ttg"].append(float(np.median(ttg[np.isfinite(ttg)])) if np.isfinite(ttg).any() else math.nan)
    return out


def grid(cols: dict, law: str, reference: str | None = None, stat: str = "min_rel_margin",
         study: str = "map") -> tuple[list, list, np.ndarray]:
    """A two-limit map (speed scale x delay): ``stat`` per cell; (speed levels, delay levels, array)."""
    rows = _rows(cols, study + "-", law, reference)
    xs, ys = MAP["speed_scale"], MAP["delay"]
    Z = np.full((len(ys), len(xs)), np.nan)
    for i, d in enumerate(ys):
        for j, s in enumerate(xs):
            m = rows & _levels_equal(cols["speed_scale"].astype(float), s) & np.isclose(cols["delay"].astype(float), d)
            if not m.any():
                continue
            if stat == "min_rel_margin":
                Z[i, j] = np.min(cols["rel_margin"][m])
            elif stat == "crossed":
                Z[i, j] = np.mean(cols["crossed"][m])
            else:
                raise ValueError(f"stat must be 'min_rel_margin' or 'crossed', got {stat!r}")
    return xs, ys, Z


def break_points(cols: dict) -> dict:
    """For each law and each scan: the mildest level at which at least one run crossed a bound.

    None where no level of the scan broke it. The baseline (first level of each scan) is the
    100 Hz controller without the limit; a law that breaks there breaks at the baseline.
    """
    out = {}
    for law, ref in CASES:
        entry = {}
        for name in LEVELS:
            sc = scan(cols, name, law, ref)
            level = None
            for lv, cr in zip(sc["level"], sc["crossed"]):
                if cr > 0:
                    level = "baseline" if lv == LEVELS[name][0] else lv
                    break
            entry[name] = level
        out[_label(law, ref or "")] = entry
    return out


def design_table(cols: dict, limit: float = 1.2) -> list[dict]:
    """One row per design case: the thesis setting ({}) and each re-tuned candidate of :data:`DESIGN`.

    Columns: law, reference, params; the wheel demand without limits at delay 0 (largest
    and median over the starts, and ``fit``, the share of starts whose demand stays within
    ``limit``); ``n_fit`` and ``crossed_fit_pioneer``, those starts' runs on the Pioneer's
    wheels (delay 0) and how many of them crossed a bound; and per delay the fraction of
    runs crossing a bound with the Pioneer's limits and without, and reaching the goal with them.
    """
    study = cols["study"].astype(str)
    rows = np.char.startswith(study, "design-")
    out = []
    for fam in ("polar", "tv"):
        fam_rows = rows & (study == f"design-{fam}")
        for ci in sorted(set(cols["case"][fam_rows].tolist())):
            m = fam_rows & (cols["case"] == ci)
            law, ref = str(cols["law"][m][0]), str(cols["reference"][m][0])
            cand = [{}] + DESIGN[(law, ref or None)]
            k = [c for (l_, r_) in CASES if (r_ is None) == (fam == "polar") for c in [(l_, r_)]]
            first = sum(1 + len(DESIGN[c]) for c in k[:k.index((law, ref or None))])
            params = cand[ci - first]
            ideal = m & np.isnan(cols["speed_scale"].astype(float))
            pio = m & np.isclose(cols["speed_scale"].astype(float), 1.0)
            d0 = np.isclose(cols["delay"].astype(float), 0.0)
            demand = cols["peak_demand"][ideal & d0]
            fit_starts = set(cols["start"][ideal & d0][demand <= limit].tolist())
            fit = pio & d0 & np.isin(cols["start"], list(fit_starts))
            row = {"law": law, "reference": ref, "params": params,
                   "peak_demand": float(np.max(demand)), "median_demand": float(np.median(demand)),
                   "fit": float(np.mean(demand <= limit)), "n_fit": int(fit.sum()),
                   "crossed_fit_pioneer": int(np.sum(cols["crossed"][fit]))}
            for d in DESIGN_DELAYS:
                dd = np.isclose(cols["delay"].astype(float), d)
                row[f"crossed_ideal_{d:g}"] = float(np.mean(cols["crossed"][ideal & dd]))
                row[f"crossed_pioneer_{d:g}"] = float(np.mean(cols["crossed"][pio & dd]))
                row[f"reached_pioneer_{d:g}"] = float(np.mean(np.isfinite(cols["time_to_goal"][pio & dd])))
            out.append(row)
    return out
