"""The core as a student reads it (issue 20): its size and shape, one stepping loop pinned to
``solve_ivp``, results with a status, defaults that are expressions, ranges as the book states them,
and a custom law whose own errors come back as its own."""
from __future__ import annotations

import ast
import dataclasses
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pputils
from pputils import LAWS, BoundViolation, SimulationError, custom_law, simulate
from pputils.simulation import ATOL_POS, integrator, prepare, rhs

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "pputils"
Q0 = (-1.0, -1.0, 0.0)


def _reading_map() -> list[pathlib.Path]:
    """The core files the README's reading map lists (its numbered items), in its order."""
    section = (ROOT / "README.md").read_text().split("### Reading map", 1)[1].split("\n### ", 1)[0]
    names = re.findall(r"^\d+\. `([\w/]+\.py)`", section, re.M)
    assert names, "the README's reading map names no file"
    return [PKG / name for name in names]


def _lines(path: pathlib.Path) -> int:
    return len(path.read_text().splitlines())


@pytest.fixture(scope="module")
def loaded():
    """What a fresh ``import pputils`` loads: its pputils files, and the heavy libraries among its imports."""
    code = ("import sys, pputils; print('\\n'.join(sorted({m.__file__ for n, m in list(sys.modules.items()) "
            "if n.startswith('pputils') and getattr(m, '__file__', None)}))); "
            "print('heavy:', *(m for m in ('matplotlib', 'sympy', 'ipywidgets', 'IPython', 'dask') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    return [pathlib.Path(f).resolve() for f in out[:-1]], out[-1].split()[1:]


def test_import_pputils_loads_a_small_core_and_no_heavy_library(loaded):
    files, heavy = loaded
    total = sum(_lines(f) for f in files)
    assert total <= 2500, f"import pputils loads {total} lines of pputils (the budget is 2,500)"
    assert not heavy, f"import pputils loads {heavy}"


def test_the_reading_map_is_true_and_small(loaded):
    files = _reading_map()
    assert {f.resolve() for f in files} | {(PKG / "__init__.py").resolve()} == set(loaded[0]), \
        "the reading map lists exactly the files import pputils loads"
    assert sum(_lines(f) for f in files) <= 2500
    laws = (PKG / "laws.py").read_text().splitlines()
    first = next(i for i, line in enumerate(laws, 1) if re.match(r"def (law|dfl)_\d", line))
    assert first <= 150, f"the first law of laws.py is at line {first}"


def _functions(path: pathlib.Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body[1:] if ast.get_docstring(node) else node.body
            yield node.name, body[-1].end_lineno - body[0].lineno + 1


def test_functions_of_the_core_are_short():
    lengths = {(f.name, name): n for f in _reading_map() for name, n in _functions(f)}
    assert lengths[("simulation.py", "simulate")] <= 60
    assert max(n for name, n in _functions(PKG / "custom.py") if name == "custom_law") <= 60
    long = {k: n for k, n in lengths.items() if n > 80}
    assert not long, f"core functions over 80 lines: {long}"


def _imports() -> tuple[dict, list]:
    """Every import between pputils modules (function-level ones included), with the implied parent
    packages, and the imports of another module's private names."""
    mods = {}
    for p in PKG.rglob("*.py"):
        parts = p.relative_to(ROOT).with_suffix("").parts
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    edges, private = {}, []
    for name, p in mods.items():
        package = name if p.name == "__init__.py" else name.rpartition(".")[0]
        deps = set()
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("pputils")):
                base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else [])) if node.level else node.module
                for alias in node.names:
                    full = f"{target}.{alias.name}"
                    deps.add(full if full in mods else target)
                    if full not in mods and alias.name.startswith("_") and not alias.name.startswith("__"):
                        private.append((name, target, alias.name))
            elif isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name.startswith("pputils")}
        implied = {".".join(d.split(".")[:i]) for d in deps for i in range(2, d.count(".") + 2)}
        edges[name] = {d for d in implied if d in mods and d != name and not name.startswith(d + ".")}
    return edges, private


def test_no_import_cycle_and_no_private_import():
    edges, private = _imports()

    def reach(start):
        seen, stack = set(), [start]
        while stack:
            for m in edges.get(stack.pop(), ()):
                if m not in seen:
                    seen.add(m)
                    stack.append(m)
        return seen
    cycles = sorted((a, b) for a in edges for b in edges[a] if a in reach(b))
    assert not cycles, f"import cycles: {cycles}"
    assert not private, f"imports of private names: {private}"


def test_no_module_only_re_exports():
    for p in PKG.rglob("*.py"):
        body = [n for n in ast.parse(p.read_text()).body if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))]
        imports = [n for n in body if isinstance(n, (ast.Import, ast.ImportFrom))]
        assert not (imports and len(imports) == len(body) and p.name != "__main__.py"), f"{p} only re-exports"


# ----------------------------------------------------------------------------- one stepping loop

@pytest.mark.parametrize("key,reference,t_final", [("3.3", None, 2.0), ("3.16", None, 0.3), ("4.20", "oscillator", 2.0)])
def test_the_stepping_loop_gives_the_numbers_of_solve_ivp(key, reference, t_final):
    """simulate's loop steps the solver exactly as solve_ivp does: the same trajectory, to the last bit."""
    res = simulate(key, Q0, reference=reference, t_final=t_final)
    s = prepare(key, Q0, reference=reference, t_final=t_final)
    method, rtol, atol = integrator(key, reference)
    atol_vec = np.full(s.y0.shape, atol)
    atol_vec[:2] = min(ATOL_POS, atol)
    with np.errstate(all="ignore"):
        ref = solve_ivp(rhs(s), (0.0, t_final), s.y0, method=method, rtol=rtol, atol=atol_vec, t_eval=res.t)
    assert res.status == "t_final" and ref.status == 0
    assert res.nfev == ref.nfev
    xg, yg, thg = ref.y[:3]
    assert np.array_equal(res.x, xg) and np.array_equal(res.y, yg) and np.array_equal(res.theta, thg)


# ----------------------------------------------------------------------------- results with a status

def _tight(key="3.3"):
    """A law given a bound it does not respect: it crosses gamma = 0.9 within 2 s from Q0."""
    return dataclasses.replace(LAWS[key], key="3.3-tight", bounds=lambda t, p: {"gamma": (-0.3 + 0 * t, 0.9 + 0 * t)})


def test_errors_return_gives_a_result_for_every_run_that_started():
    crossed = simulate(_tight(), Q0, errors="return")
    assert crossed.status == "violated" and not crossed.success and "gamma reached its bound" in crossed.message
    with pytest.raises(BoundViolation) as info:
        crossed.raise_for_status()
    assert info.value.coordinate == "gamma" and info.value.result is crossed
    spent = simulate("3.16", Q0, max_evals=100, errors="return")
    assert spent.status == "failed" and not spent.success and "max_evals" in spent.message
    with pytest.raises(SimulationError):
        spent.raise_for_status()
    ok = simulate("3.16c", Q0, t_final=0.2)
    assert ok.success and ok.raise_for_status() is ok


def test_errors_raise_is_the_default_and_keeps_the_result():
    with pytest.raises(SimulationError) as info:
        simulate("3.16", Q0, max_evals=100)
    assert info.value.result.status == "failed" and np.isfinite(info.value.result.x).all()
    with pytest.raises(ValueError, match="errors"):
        simulate("3.16", Q0, errors="ignore")


# ----------------------------------------------------------------------------- defaults and ranges

def test_a_default_may_be_an_expression_of_another_parameter():
    """Fig 4.10: kd = 0.2 rho_bar and kn2 = 0.4 rho_bar, so they follow rho_bar when it is set."""
    at_default = prepare("4.20", Q0, reference="oscillator").p
    assert (at_default["kd"], at_default["kn2"]) == (0.2 * 0.5, 0.4 * 0.5)
    moved = prepare("4.20", Q0, reference="oscillator", rho_bar=0.8).p
    assert (moved["kd"], moved["kn2"]) == (0.2 * 0.8, 0.4 * 0.8)
    assert prepare("4.20", Q0, reference="oscillator", rho_bar=0.8, kd=0.05).p["kd"] == 0.05
    info = {p.name: p for p in LAWS["4.20"].parameters(Q0, "oscillator")}
    assert info["kd"].default == "0.2 rho_bar" and info["kd"].from_start


@pytest.mark.parametrize("rho_bar", [0.0, 1.2, 3.0])
def test_rho_bar_lies_in_the_range_the_book_states(rho_bar):
    with pytest.raises(ValueError, match=r"rho_bar = .* must be in \(0, 1\] \(4\.19\)"):
        simulate("4.20", Q0, rho_bar=rho_bar)


def test_rho_bar_one_is_allowed():
    assert simulate("4.20", Q0, rho_bar=1.0, t_final=1.0).status == "t_final"


# ----------------------------------------------------------------------------- a law of your own

def _aicardi(t, r, gamma, delta, p):
    import math
    s = math.sin(gamma) * math.cos(gamma) / gamma if gamma else 1.0
    return p["k1"] * r * math.cos(gamma), p["k2"] * gamma + p["k1"] * s * (gamma + p["k3"] * delta)


def test_a_custom_law_is_checked_once_when_it_is_built():
    with pytest.raises(ValueError, match="returned None at the start"):
        custom_law(lambda t, r, gamma, delta, p: None)
    with pytest.raises(ValueError, match="must take 5 arguments"):
        custom_law(lambda t, r, gamma, p: (r, gamma))
    law = custom_law(_aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0})
    assert simulate(law, Q0).status == "goal"


def test_your_own_exception_comes_back_as_yours_with_where_it_happened():
    def buggy(t, r, gamma, delta, p):
        if t > 0.5:
            return {"oops": 1}["nope"]  # a bug of the student's, after the start
        return _aicardi(t, r, gamma, delta, p)
    law = custom_law(buggy, params={"k1": 1.0, "k2": 3.0, "k3": 2.0})
    with pytest.raises(KeyError) as info:
        simulate(law, Q0)
    notes = " ".join(getattr(info.value, "__notes__", []))
    assert "raised by buggy at t = " in notes and "coordinates" in notes
    assert info.traceback[-1].name == "buggy"  # the traceback ends at the student's line


def test_pputils_custom_law_is_the_function_of_the_custom_module():
    from pputils.custom import custom_law as direct
    assert pputils.custom_law is direct and "custom_law" in pputils.__all__
