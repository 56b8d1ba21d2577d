"""A student's path (issue 10): own laws of every family, scalar-only code, clear messages,
parameter discovery (Law.parameters, help, the CLI) and the notebook tooling."""
from __future__ import annotations

import json
import math
import pydoc
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pputils
from pputils import custom_law, simulate

Q0 = (-1.0, -1.0, 0.0)
ROOT = Path(__file__).resolve().parents[1]


def scalar_aicardi(t, r, gamma, delta, p):
    """(3.3) written with math and an if: floats only."""
    if gamma != 0:
        s = math.sin(gamma) * math.cos(gamma) / gamma
    else:
        s = 1.0
    return p["k1"] * r * math.cos(gamma), p["k2"] * gamma + p["k1"] * s * (gamma + p["k3"] * delta)


def test_custom_law_is_exported_at_top_level():
    assert pputils.custom_law is pputils.custom.custom_law
    assert "custom_law" in pputils.__all__


def test_scalar_only_polar_law_matches_the_registry_law():
    law = custom_law(scalar_aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0}, t_final=12.0)
    with pytest.raises((TypeError, ValueError)):  # it really does not take arrays
        scalar_aicardi(0.0, np.ones(3), np.ones(3), np.ones(3), {"k1": 1.0, "k2": 3.0, "k3": 2.0})
    mine, ref = simulate(law, Q0), simulate("3.3", Q0)
    assert mine.status == ref.status == "goal"
    assert len(mine.t) == len(ref.t) and np.allclose(mine.x, ref.x, atol=1e-6) and np.allclose(mine.v, ref.v, atol=1e-6)
    assert mine.time_to_goal() == pytest.approx(ref.time_to_goal(), abs=1e-3)


def test_scalar_only_law_built_as_a_law_record_directly():
    """A Law record of your own takes arrays once its functions are wrapped (custom_law does it for you)."""
    from pputils.custom import pointwise
    law = pputils.Law("mine", "mine", "polar", pointwise(scalar_aicardi), lambda t, r, g, d, p: r * r, lambda *a: 0.0,
                      {}, {"none": {"k1": 1.0, "k2": 3.0, "k3": 2.0}}, {"none": 12.0})
    res = simulate(law, Q0)
    assert res.status == "goal" and np.allclose(res.V, res.r ** 2)


def test_scalar_only_bounds_and_lyapunov():
    bounds = lambda t, p: {"gamma": (-math.pi / 2, math.pi / 2) if t >= 0 else (0.0, 0.0)}  # noqa: E731
    lyap = lambda t, r, g, d, p: 0.5 * (r * r + g * g + p["k3"] * d * d) if r > 0 else 0.0  # noqa: E731
    law = custom_law(scalar_aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0}, bounds=bounds, lyapunov=lyap)
    res = simulate(law, Q0)
    assert res.bounds["gamma"][1].shape == res.t.shape and np.all(res.bounds["gamma"][1] == math.pi / 2)
    assert res.margins()["gamma"]["respected"]
    assert np.allclose(res.V, 0.5 * (res.r ** 2 + res.gamma ** 2 + 2 * res.delta ** 2))
    with pytest.raises(ValueError, match=r"gamma\(0\) = .* must lie strictly inside"):
        simulate(law, (-1.0, -1.0, 3.0))  # start outside the bound: refused before the run


def test_scalar_only_law_in_the_batch_simulator():
    from pputils.verification.batch import simulate_batch
    law = custom_law(scalar_aicardi, params={"k1": 1.0, "k2": 3.0, "k3": 2.0}, t_final=12.0)
    out = simulate_batch(law, np.array([[-1.0, -1.0, 0.0], [1.0, -0.5, 0.4]]))
    assert np.all(out.final_error < 0.01)


def test_custom_dfl_law_with_math_matches_2_17():
    def pd(t, ex, ey, dex, dey, p):
        return -p["kp"] * ex - p["kd"] * dex, -p["kp"] * ey - p["kd"] * math.fsum([dey]) * 1.0
    law = custom_law(pd, family="dfl", params={"kp": 1.0, "kd": 2.0})
    assert not law.regulates_heading and "xi0" in law.defaults["none"]
    mine = simulate(law, Q0)
    ref = simulate("2.17", Q0)
    assert mine.time_to_goal() == pytest.approx(ref.time_to_goal(), abs=1e-3)
    with pytest.raises(ValueError, match="xi0 = 0.0 must be finite and non-zero"):
        simulate(law, Q0, xi0=0.0)


def test_custom_dfl_law_with_bounds_detects_a_crossing():
    law = custom_law(lambda t, ex, ey, dex, dey, p: (0.0 * ex, 0.0 * ey), family="dfl", params={},
                     bounds=lambda t, p: {"ex": (-2.0 + 0 * t, 2.0 - 0.5 * t)}, t_final=10.0)
    with pytest.raises(pputils.BoundViolation) as exc:
        simulate(law, Q0, xi0=1.0)  # coasting at 1 m/s: ex = -1 + t meets 2 - t/2 at t = 2
    assert exc.value.coordinate == "ex" and exc.value.t == pytest.approx(2.0, abs=1e-3)


def test_custom_tv_law_with_both_references_and_a_bound():
    def tv(t, e1, e2, e3, vd, p):
        return -p["k1"] * e1, -p["k2"] * vd * e2 - p["k3"] * math.sin(e3)
    law = custom_law(tv, family="tv", params={"k1": 0.5, "k2": 2.0, "k3": 1.0}, t_final=60.0,
                     bounds=lambda t, p: {"e3": (-math.pi / 2, math.pi / 2)})
    assert law.references == ("heating", "oscillator")
    for ref in law.references:
        res = simulate(law, Q0, reference=ref)
        assert res.goal_error[-1] < 0.2 and res.margins()["e3"]["respected"]
    with pytest.raises(ValueError, match="kd = 3 must be < 2 sqrt"):
        simulate(law, Q0, reference="oscillator", kd=3.0, kn2=2.0)


def test_missing_parameter_names_it_and_the_known_ones():
    with pytest.raises(ValueError, match=r"parameter 'k9' is not set; the law's parameters are: k1 \(declare"):
        custom_law(lambda t, r, g, d, p: (p["k1"] * r, p["k9"] * g), params={"k1": 1.0})  # the call when built
    # a built-in law called by a student's wrapper with too few parameters: same message
    from pputils.laws import law_3_5
    with pytest.raises(ValueError, match=r"parameter 'rho0' is not set; the law's parameters are: k1, k2, k3"):
        custom_law(lambda t, r, g, d, p: law_3_5(t, r, g, d, p), params={"k1": 0.02, "k2": 20.0, "k3": 2.0})


def test_no_keyerror_from_a_builtin_law_with_partial_parameters():
    from pputils.registry import Params
    with pytest.raises(ValueError, match=r"law 3.5: parameter 'M' is not set"):
        pputils.LAWS["3.5"].control(0.0, 1.0, 0.1, 0.1, Params({"k1": 1, "k2": 1, "k3": 1, "rho0": 3,
                                                                 "rho_inf": 0.1, "l": 1}, "3.5"))


def test_parameters_resolve_start_dependent_defaults():
    info = {p.name: p for p in pputils.LAWS["3.16"].parameters((-1, -1, 0))}
    assert info["rho0_r"].value == pytest.approx(2 * math.sqrt(2)) and info["rho0_r"].from_start
    assert "rho0_r = 2.828427" in str(info["rho0_r"]) and "2 r(0)" in str(info["rho0_r"])
    assert info["k2"].equation == "(3.16)" and not info["k2"].from_start
    far = {p.name: p.value for p in pputils.LAWS["3.16"].parameters((3, 4, 0))}
    assert far["rho0_r"] == pytest.approx(10.0)
    osc = {p.name: p.value for p in pputils.LAWS["4.23"].parameters((-2, 1, 0), reference="oscillator")}
    assert osc["xd0"] == -2.0 and "kn2" in osc
    with pytest.raises(ValueError, match="takes no reference"):
        pputils.LAWS["3.16"].parameters(reference="heating")


def test_help_of_a_law_shows_its_own_doc():
    text = pydoc.render_doc(pputils.LAWS["3.16"], renderer=pydoc.plaintext)
    assert "Law 3.16: prescribed performance on r" in text and "rho0_r = 2.828427" in text
    assert "bounded coordinates: r, gamma" in text and "(3.17)" in text
    assert "Law 4.23" in pputils.LAWS["4.23"].__doc__ and "oscillator" in pputils.LAWS["4.23"].__doc__
    assert pputils.Law.__doc__.startswith("A control law")  # the class keeps its own docstring


def test_messages_name_a_start_dependent_default():
    with pytest.raises(ValueError, match=r"You did not set rho0: its default depends on the start .*2 r\(0\) = 0.004"):
        simulate("3.5", (0.002, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"You did not set xd0: .*x\(0\) in the goal frame = 0"):
        simulate("4.2", (0.0, -1.0, 0.0), reference="oscillator")
    with pytest.raises(ValueError) as exc:  # a parameter the student set: no note about defaults
        simulate("3.5", Q0, k3=0.5)
    assert "did not set" not in str(exc.value)


@pytest.mark.parametrize("law", ["3.3", "3.16", "2.19"])
def test_a_start_at_the_goal_says_so(law):
    with pytest.raises(ValueError, match=r"starts at the goal position"):
        simulate(law, (0.0, 0.0, 0.2))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pputils", *args], capture_output=True, text=True, timeout=900)


def test_cli_laws_lists_every_law():
    out = _cli("laws")
    assert out.returncode == 0, out.stderr
    for key in pputils.LAWS:
        assert any(line.split()[0] == key for line in out.stdout.splitlines()[1:])
    line316 = next(line for line in out.stdout.splitlines() if line.startswith("3.16 "))
    assert "polar" in line316 and "r, gamma" in line316
    line423 = next(line for line in out.stdout.splitlines() if line.startswith("4.23 "))
    assert "heating, oscillator" in line423 and "e3" in line423
    data = json.loads(_cli("laws", "--json").stdout)
    assert data["3.16"]["bounded"] == ["r", "gamma"] and data["4.2"]["references"] == ["heating", "oscillator"]


def test_cli_params_resolves_defaults_for_the_start():
    out = _cli("params", "3.16", "--q0", "-1", "-1", "0")
    assert out.returncode == 0, out.stderr
    assert "rho0_r = 2.828427" in out.stdout and "(3.16)" in out.stdout
    out = _cli("params", "4.23", "--q0", "-2", "1", "0", "--reference", "oscillator")
    assert "xd0 = -2" in out.stdout and "kn2" in out.stdout
    bad = _cli("params", "9.9")
    assert bad.returncode == 2 and "unknown law" in bad.stderr


def test_cli_every_option_has_help_and_the_summary_carries_the_message():
    from pputils.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        for action in p._actions:
            if action.dest != "help":
                assert action.help, f"{name} {action.option_strings or action.dest} has no help text"
    out = _cli("simulate", "3.16", "--q0", "-1", "-1", "0")
    summary = json.loads(out.stdout)
    assert summary["message"].startswith(("at rest at the goal", "stopped at r", "reached t_final"))


@pytest.mark.slow
def test_a_stale_saved_output_fails_naming_the_cell(tmp_path):
    """`pytest --nbval-saved-run` (book/conftest.py; what `make test` runs after the book build)
    compares saved outputs with an executed copy, no kernel. A real chapter as the executed copy;
    the saved notebooks are: the same (passes); a digit changed in a value glued into the prose (fails, naming
    the cell as Jupyter shows it and the refresh command); that change in a cell marked
    ``# NBVAL_IGNORE_OUTPUT`` or tagged ``nbval-ignore-output`` (passes); other code in the cell
    than the executed copy's (fails); no executed copy (fails). One pytest process for all."""
    import copy
    import shutil

    import nbformat
    executed = nbformat.read(ROOT / "book" / "ch6_conclusions.ipynb", as_version=4)

    def code(nb):
        return [c for c in nb.cells if c.cell_type == "code"]

    def printed(cell):  # (output, key) of the text outputs with a digit: printed, or glued into the prose
        return [(o, "text") if o.output_type == "stream" else (o.data, k) for o in cell.outputs
                for k in (["text"] if o.output_type == "stream" else [k for k in o.get("data", {}) if
                                                                      k.endswith("text/plain")])
                if re.search(r"\d", (o if o.output_type == "stream" else o.data)[k])]
    num = next(i for i, c in enumerate(code(executed)) if printed(c) and "NBVAL" not in c.source
               and not any(t.startswith("nbval") for t in c.metadata.get("tags", [])))
    stale = copy.deepcopy(executed)
    out, key = printed(code(stale)[num])[0]
    out[key] = re.sub(r"\d", lambda m: str((int(m.group()) + 1) % 10), out[key], count=1)
    comment, tag, other = copy.deepcopy(stale), copy.deepcopy(stale), copy.deepcopy(executed)
    code(comment)[num].source = "# NBVAL_IGNORE_OUTPUT\n" + code(comment)[num].source
    code(tag)[num].metadata.setdefault("tags", []).append("nbval-ignore-output")
    code(other)[num].source += "\n"
    (tmp_path / "run").mkdir()
    for name, saved in {"same": executed, "stale": stale, "comment": comment, "tag": tag, "other": other,
                        "unrun": executed}.items():
        nbformat.write(saved, tmp_path / f"{name}.ipynb")
        run = copy.deepcopy(comment if name == "comment" else executed)
        glued = {}  # as myst-nb writes the run: glued values apart, in <name>.glue.json, by name
        for cell in code(run):
            for o in [o for o in cell.outputs if "scrapbook" in o.get("metadata", {})]:
                prefix = o.metadata.scrapbook.mime_prefix
                glued[o.metadata.scrapbook.name] = {**o, "data": {k[len(prefix):]: v for k, v in o.data.items()}}
                cell.outputs.remove(o)
        if name != "unrun":
            nbformat.write(run, tmp_path / "run" / f"{name}.ipynb")
            (tmp_path / "run" / f"{name}.glue.json").write_text(json.dumps(glued))
    shutil.copy(ROOT / "book" / "conftest.py", tmp_path / "conftest.py")
    got = subprocess.run([sys.executable, "-m", "pytest", "-q", "-rfE", "-p", "no:xdist", "--nbval-saved-run",
                          str(tmp_path / "run"), "."], capture_output=True, text=True, timeout=900, cwd=tmp_path)
    failed = sorted(set(re.findall(r"^(?:FAILED|ERROR) (\w+)\.ipynb::Cell (\d+)", got.stdout, re.M)))
    assert got.returncode == 1 and ("stale", str(num)) in failed and ("other", str(num)) in failed, got.stdout[-3000:]
    assert {name for name, _ in failed} == {"stale", "other", "unrun"}, failed
    assert len([f for f in failed if f[0] != "unrun"]) == 2, failed
    cell = code(stale)[num]
    assert f"stale.ipynb: the cell shown as [{cell.execution_count}] in Jupyter (nbval's Cell {num}," in got.stdout
    assert "Cell outputs differ" in got.stdout and "make notebooks NB=" in got.stdout
    assert "has other code in this cell" in got.stdout and "the book build did not run it" in got.stdout


@pytest.mark.parametrize("path", sorted((ROOT / "book").glob("*.ipynb")), ids=lambda p: p.stem)
def test_the_prose_values_jupyterlab_shows_are_the_glued_ones(path):
    """Each markdown cell keeps the values of its {eval} expressions (what JupyterLab shows before any cell
    runs), equal to the notebook's glue outputs, which nbval proves current: change a glued value and
    this fails until `make notebooks` writes both again. A quoted name nobody glues is refused."""
    import copy

    from pputils.claims import inline
    nb = json.loads(path.read_text())
    expected = copy.deepcopy(nb)
    inline.expression_results(expected)
    for i, (have, want) in enumerate(zip(nb["cells"], expected["cells"])):
        assert have["metadata"].get("user_expressions") == want["metadata"].get("user_expressions"), (
            f"{path.name}, cell {i}: the saved values of the prose differ from the glue outputs; run make notebooks NB={path.stem}")
    quoted = [c for c in expected["cells"] if c["metadata"].get("user_expressions")]
    if quoted:
        quoted[0]["source"] = "".join(quoted[0]["source"]) + " {eval}`claims.glued.nobody_glues_this`"
        with pytest.raises(KeyError, match="nobody_glues_this"):
            inline.expression_results(expected)


def test_install_cells_follow_the_repository_setting(tmp_path):
    """Every notebook has one install cell; it is the one _config.yml's repository.url implies."""
    import nbformat

    from pputils import launch
    url, branch = launch.repository(ROOT / "_config.yml")
    expected = launch.install_cell_source(url, branch)
    for path in sorted((ROOT / "book").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        cells = [c for c in nb.cells if launch.INSTALL_TAG in c.metadata.get("tags", [])]
        assert len(cells) == 1 and cells[0].source == expected, f"{path.name}: run `make notebooks`"
    if not url:
        assert "github.com" not in expected and "pip install -e ." in expected
    with_repo = launch.install_cell_source("https://example.org/me/pp", "dev")
    assert "git+https://example.org/me/pp@dev" in with_repo
    with pytest.raises(ValueError, match="repository.url"):
        bad = tmp_path / "_config.yml"
        bad.write_text("repository:\n  url: not-a-url\n")
        launch.repository(bad)


@pytest.mark.slow
def test_make_targets_work_from_any_folder(tmp_path):
    """Run from another folder, `make -f .../Makefile` still runs the project's tools on its files:
    the notebooks target reaches scripts/execute_notebooks.py (which lists the book's notebooks
    when asked for one it lacks), the lab target starts JupyterLab on book/ (its settings shown)."""
    make = ["make", "--no-print-directory", "-f", str(ROOT / "Makefile")]
    out = subprocess.run([*make, "notebooks", "NB=no-such-chapter"], capture_output=True, text=True, cwd=tmp_path,
                         timeout=900)
    assert out.returncode != 0 and "no notebook 'no-such-chapter'" in out.stderr and "ch3_polar" in out.stderr, out.stderr
    out = subprocess.run([*make, "lab", "LAB_ARGS=--show-config"], capture_output=True, text=True, cwd=tmp_path,
                         timeout=900)
    assert out.returncode == 0, out.stderr
    assert f"root_dir = '{ROOT / 'book'}'" in out.stdout.replace('"', "'"), out.stdout


def test_q0_everywhere():
    """simulate, the chapter-4 runs, the Fig 4.15 tuning cache key, turtlesim and chapter 5 take q0."""
    import inspect

    from pputils.ros import turtlesim as ts
    from pputils.figures import polar, ros, time_varying as ftv, tuning
    a = ftv.run("4.20", "heating", q0=(-1.0, -1.0, 0.3), t_final=5.0)
    b = ftv.run("4.20", "heating", theta0=0.3, t_final=5.0)  # the slider keyword still works
    assert a.q0 == b.q0 == (-1.0, -1.0, 0.3) and np.array_equal(a.x, b.x)
    log = ts.run("3.3", q0=(2.0, 3.0, 0.5), t_final=1.0)
    old = ts.run("3.3", start=(2.0, 3.0, 0.5), t_final=1.0)
    assert log.q0 == (2.0, 3.0, 0.5) and np.array_equal(log.x, old.x)
    assert ros.turtle_run("3.3", q0=(2.0, 3.0, 0.5), t_final=1.0).q0 == (2.0, 3.0, 0.5)
    for fn in (polar.run, polar.fig_3_10, ftv.run, tuning.tuned, ros.turtle_run, ros.turtle_figure, simulate):
        assert "q0" in inspect.signature(fn).parameters, fn.__name__


def test_launch_buttons_only_with_a_repository():
    from types import SimpleNamespace

    from pputils import launch
    buttons = {"binderhub_url": "https://mybinder.org", "colab_url": "https://colab.research.google.com"}
    empty = SimpleNamespace(html_theme_options={"repository_url": "", "launch_buttons": dict(buttons)})
    launch._drop_launch_buttons(None, empty)
    assert "launch_buttons" not in empty.html_theme_options
    real = SimpleNamespace(html_theme_options={"repository_url": "https://github.com/me/pp", "launch_buttons": buttons})
    launch._drop_launch_buttons(None, real)
    assert real.html_theme_options["launch_buttons"] == buttons


# ----------------------------------------------------------------------------- custom_law's contract (issue 16)

def _pol(t, r, g, d, p):
    return r * np.cos(g), 2.0 * g


def _tv(t, e1, e2, e3, vd, p):
    return e1, e2 + e3


def _entry(name):
    """One run of ``law`` through simulate, simulate_batch or simulate_robot (short horizon)."""
    from pputils.verification.batch import simulate_batch
    from pputils.beyond.robot import simulate_robot
    return {"simulate": lambda law: simulate(law, Q0, t_final=2.0),
            "batch": lambda law: simulate_batch(law, [Q0, (1.0, 0.5, 0.3)], t_final=2.0),
            "robot": lambda law: simulate_robot(law, Q0, t_final=2.0)}[name]


ENTRIES = ["simulate", "batch", "robot"]


@pytest.mark.parametrize("fn, family, expected", [
    (_pol, "tv", r"control\(t, e1, e2, e3, vd, p\) -> \(u1, u2\), but _pol\(t, r, g, d, p\)"),
    (_tv, "polar", r"control\(t, r, gamma, delta, p\) -> \(v, omega\), but _tv"),
    (_pol, "dfl", r"control\(t, ex, ey, dex, dey, p\)"),
    (lambda t, r: (r, r), "polar", r"must take 5 arguments"),
])
def test_custom_law_checks_the_signature_for_its_family(fn, family, expected):
    with pytest.raises(ValueError, match=expected):
        custom_law(fn, family=family)
    custom_law(lambda *args: (args[1], args[2]), family=family)          # *args is fine
    custom_law(lambda t, a, b, c, d=0.0, p=None, *rest: (a, b), family=family)  # so are defaults
    with pytest.raises(ValueError, match=r"lyapunov of family 'polar' must take 5 arguments"):
        custom_law(_pol, lyapunov=lambda t, r, p: r)
    with pytest.raises(ValueError, match=r"bounds of family 'polar' must take 2 arguments"):
        custom_law(_pol, bounds=lambda t: {"r": (0.0, 9.0)})


@pytest.mark.parametrize("kwargs, expected", [
    ({"params": [1]}, r"params must be a dict of parameter names to numbers .* got \[1\] \(a list\)"),
    ({"params": "k"}, r"params must be a dict .* \(a str\)"),
    ({"params": {1: 2.0}}, r"parameter names must be strings, got 1 \(an int\)"),
    ({"checks": 5}, r"checks must be a function or None, got 5"),
    ({"bounds": 5}, r"bounds must be a function or None, got 5"),
    ({"lyapunov": "V"}, r"lyapunov must be a function or None"),
])
def test_custom_law_validates_its_declarations(kwargs, expected):
    with pytest.raises(ValueError, match=expected):
        custom_law(_pol, **kwargs)


@pytest.mark.parametrize("entry", ENTRIES)
def test_custom_law_checks_that_raise_a_bug_are_reported(entry):
    """A bug in the student's checks is the student's own exception, in every simulator."""
    law = custom_law(_pol, params={"k": 1.0}, checks=lambda p: p + 1)
    with pytest.raises(TypeError, match="unsupported operand"):
        _entry(entry)(law)
    with pytest.raises(ValueError, match="k must be positive"):  # a ValueError of the student's checks passes
        simulate(custom_law(_pol, params={"k": -1.0}, checks=lambda p: _raise_if(p["k"] <= 0, "k must be positive")),
                 Q0)


def _raise_if(cond, message):
    if cond:
        raise ValueError(message)


BAD_OUTPUTS = [None, 1.0, ("a", "b"), [1.0, 2.0, 3.0], np.zeros(3), {"v": 1.0}, (1 + 1j, 0.0), (True, False),
               (1.0, "x"), (10 ** 400, 0.0)]


@pytest.mark.parametrize("out", BAD_OUTPUTS, ids=[repr(o)[:20] for o in BAD_OUTPUTS])
def test_custom_law_refuses_a_bad_output_of_the_control_function(out):
    """Checked once, when the law is built: the control function is called at the start."""
    with pytest.raises(ValueError, match=r"^custom law custom: the control function returned .* at the start "
                                         r"\(-1, -1, 0\); it must return \(v, omega\): two real numbers") as info:
        custom_law(lambda t, r, g, d, p: out)
    assert repr(out)[:10] in str(info.value) or isinstance(out, np.ndarray)


def test_custom_law_complex_outputs_are_refused_not_truncated():
    with pytest.raises(ValueError, match="two real numbers"):
        custom_law(lambda t, r, g, d, p: (r * np.cos(g) + 0j, 2.0 * g))


def test_custom_law_good_outputs_still_run():
    from pputils.verification.batch import simulate_batch
    as_array = custom_law(lambda t, r, g, d, p: np.array([r * np.cos(g), 2.0 * g]), t_final=3.0)
    as_list = custom_law(lambda t, r, g, d, p: [r * np.cos(g), 2.0 * g], t_final=3.0)
    ints = custom_law(lambda t, r, g, d, p: (0, 0), t_final=1.0)
    for law in (as_array, as_list, ints):
        assert simulate(law, Q0).status in ("goal", "t_final")
        assert set(simulate_batch(law, [Q0, (1.0, 0.5, 0.3)]).status) <= {"goal", "t_final"}


def _zero_div(t, r, g, d, p):
    return (1.0 / 0.0 if t > 0.5 else -r), -g


def _domain(t, r, g, d, p):
    return (math.sqrt(-1.0) if t > 0.5 else -r), -g


def _overflow(t, r, g, d, p):
    return (math.exp(1000.0) if t > 0.5 else -r), -g


@pytest.mark.parametrize("fn", [_zero_div, _overflow])
def test_custom_law_math_errors_stop_every_simulator_alike(fn):
    """An ArithmeticError inside the law is nan there, as numpy would give: SimulationError, batch/robot
    status "failed". (A math domain error is a ValueError: the student's own, see below.)"""
    from pputils.verification.batch import simulate_batch
    from pputils.beyond.robot import simulate_robot
    law = custom_law(fn)
    with pytest.raises(pputils.SimulationError) as info:
        simulate(law, Q0, t_final=2.0)
    assert 0.4 < info.value.t <= 0.6 and info.value.result is not None
    # (-1, 0.5, 0.3): from (1, 0.5, 0.3) this law is stiff before t = 0.5 and spends the batch budget
    assert list(simulate_batch(law, [Q0, (-1.0, 0.5, 0.3)], t_final=2.0).status) == ["failed", "failed"]
    assert simulate_robot(law, Q0, t_final=2.0).status == "failed"


def _type_bug(t, r, g, d, p):
    return None + 1


def _name_bug(t, r, g, d, p):
    return undefined_name, g  # noqa: F821


@pytest.mark.parametrize("fn, exc", [(_type_bug, TypeError), (_name_bug, NameError)])
def test_custom_law_a_bug_in_the_control_function_is_reported(fn, exc):
    """A bug at the start is found when the law is built: the student's own exception, with a note of where."""
    with pytest.raises(exc) as info:
        custom_law(fn)
    assert f"raised by {fn.__name__} at t = 0, coordinates (1.41421" in " ".join(info.value.__notes__)


def _late_bug(t, r, g, d, p):
    return (-r if t < 0.3 else None + 1), -g


@pytest.mark.parametrize("entry", ENTRIES)
def test_custom_law_a_bug_during_the_run_propagates_from_every_simulator(entry):
    law = custom_law(_late_bug)
    with pytest.raises(TypeError) as info:
        _entry(entry)(law)
    assert "raised by _late_bug at t = " in " ".join(info.value.__notes__)


def test_custom_law_a_math_domain_error_is_the_students_own():
    with pytest.raises(ValueError, match="math domain error"):
        simulate(custom_law(_domain), Q0, t_final=2.0)


@pytest.mark.parametrize("bounds, expected", [
    (lambda t, p: {"zz": (0.0, 1.0)}, r"with coordinates among r, gamma, delta; got 'zz'"),
    (lambda t, p: None, r"but it returned None"),
    (lambda t, p: [1, 2], r"but it returned \[1, 2\]"),
    (lambda t, p: {"r": 5.0}, r"the bound on r is 5.0"),
    (lambda t, p: {"r": ("a", "b")}, r"the bound on r is \('a', 'b'\)"),
    (lambda t, p: {"r": (5.0, 0.0)}, r"lower < upper; at t = 0 the bound on r is \(5.0, 0.0\)"),
    (lambda t, p: {"r": (0.0, 1j)}, r"the bound on r is \(0.0, 1j\)"),
])
def test_custom_law_validates_its_bounds_when_built(bounds, expected):
    with pytest.raises(ValueError, match=expected) as info:
        custom_law(_pol, bounds=bounds)
    assert str(info.value).startswith("custom law custom: bounds(t, p) ")


def test_custom_law_bounds_coordinates_per_family():
    custom_law(_tv, family="tv", bounds=lambda t, p: {"e3": (-2.0, 2.0), "e1": (-np.inf, 9.0)})
    custom_law(lambda t, ex, ey, dex, dey, p: (ex, ey), family="dfl", bounds=lambda t, p: {"ex": (-3.0, 3.0)})
    with pytest.raises(ValueError, match="coordinates among e1, e2, e3; got 'r'"):
        custom_law(_tv, family="tv", bounds=lambda t, p: {"r": (0.0, 1.0)})
    with pytest.raises(ValueError, match="coordinates among ex, ey, dex, dey, xi; got 'gamma'"):
        custom_law(lambda t, ex, ey, dex, dey, p: (ex, ey), family="dfl", bounds=lambda t, p: {"gamma": (0.0, 1.0)})
    with pytest.raises(ZeroDivisionError):  # bounds that raise when built: the student's own exception
        custom_law(_pol, bounds=lambda t, p: 1 / 0)


def test_a_custom_law_run_does_not_depend_on_the_runs_before_it():
    """The array-or-point choice is made at every call, not remembered: same input, same output."""
    from pputils.verification.batch import simulate_batch
    law = custom_law(lambda t, r, g, d, p: ((-r if t > 0.2 else -0.5 * r), -g))  # `t > 0.2` refuses 2+ poses
    first = simulate_batch(law, [Q0], t_final=0.6)
    simulate_batch(law, [Q0, (-1.0, 0.5, 0.3)], t_final=0.6)  # this one goes point by point
    again = simulate_batch(law, [Q0], t_final=0.6)
    assert np.array_equal(first.final_state, again.final_state) and first.n_work == again.n_work
