"""Command line: ``python -m pputils simulate LAW --q0 X Y THETA ...`` and ``python -m pputils figures --out DIR``.

``python -m pputils laws`` lists the laws; ``python -m pputils params LAW [--q0 X Y THETA]``
prints a law's parameters with their defaults for that start, meanings and equations;
``python -m pputils check LAW`` (a key or ``FILE.py:NAME``) the book's verification of a law.

Bad input exits with status 2 and one line on stderr (no traceback); a simulation that
crosses a bound or cannot continue exits with status 1 and one line on stderr. Negative
numbers and expressions are written as people type them (``--q0 -1 -1 -pi/2``,
``--q0 -1e-3 -1 0``). Success prints strict JSON (no ``NaN`` or ``Infinity`` literals: a
non-finite value is printed as ``null`` and listed under ``"notes"``); numpy and scipy
warnings do not reach stderr, they are listed under ``"warnings"`` in that JSON.
"""
from __future__ import annotations

import argparse
import ast
import csv
import json
import math
import operator
import sys
import warnings

import numpy as np

from .registry import LAWS, get_law
from .simulation import SimulationError, simulate

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
        ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos}


#: longest expression :func:`number` accepts (deep nesting would exhaust the parser's recursion)
MAX_EXPRESSION = 200


def number(text: str) -> float:
    """Parse a number or a small arithmetic expression with ``pi`` (e.g. ``pi/2``, ``-0.5*pi``, ``1e-3``).

    Parameters
    ----------
    text : str
        The expression: numbers, ``pi``, ``+ - * / **`` and parentheses.

    Returns
    -------
    float
        Its value, a finite real number.

    Raises
    ------
    argparse.ArgumentTypeError
        If ``text`` is not such an expression, is longer than :data:`MAX_EXPRESSION`
        characters, or its value is not a finite real number (``1/0``, ``10**10**10``,
        ``(-1)**0.5``, ``True``).

    Examples
    --------
    >>> number("-pi/2")
    -1.5707963267948966
    >>> number("2*10**-3")
    0.002
    """
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if (isinstance(node, ast.Constant) and isinstance(node.value, (int, float))
                and not isinstance(node.value, bool)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        raise ValueError
    if not isinstance(text, str) or len(text) > MAX_EXPRESSION:
        raise argparse.ArgumentTypeError(f"not a number: {str(text)[:40]!r}... (longer than {MAX_EXPRESSION} "
                                          "characters)")
    try:
        value = ev(ast.parse(text.strip(), mode="eval"))
        if isinstance(value, complex):  # (-1)**0.5
            raise argparse.ArgumentTypeError(f"not a real number: {text.strip()!r} is complex")
        value = float(value)
    except OverflowError:
        raise argparse.ArgumentTypeError(f"not a finite number: {text.strip()!r} overflows") from None
    except (SyntaxError, ValueError, TypeError, ZeroDivisionError, RecursionError, MemoryError):
        raise argparse.ArgumentTypeError(f"not a number: {text.strip()!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text.strip()!r} = {value}")
    return value


def _is_number(text: str) -> bool:
    try:
        number(text)
    except argparse.ArgumentTypeError:
        return False
    return True


def protect_negatives(argv: list[str]) -> list[str]:
    """Let argparse read ``-1e-3`` or ``-pi/2`` as a value, not as an unknown option.

    argparse takes any word that starts with ``-`` for an option unless it looks like
    ``-1`` or ``-1.5``. A word that starts with a single ``-`` and is a number expression
    (:func:`number`) gets a leading space here, which argparse does not read as an
    option and :func:`number` strips.

    Parameters
    ----------
    argv : list of str
        The command line words after the program name.

    Returns
    -------
    list of str
        The same words, number expressions protected.

    Examples
    --------
    >>> protect_negatives(["--q0", "-1e-3", "-1", "-pi/2", "-h"])
    ['--q0', ' -1e-3', ' -1', ' -pi/2', '-h']
    """
    return [f" {a}" if a.startswith("-") and not a.startswith("--") and _is_number(a) else a for a in argv]


def _assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"--set takes NAME=VALUE, got {text!r}")
    return name.strip(), number(value)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2
        message = " ".join(str(message).split())
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m pputils", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sim = sub.add_parser("simulate", help="simulate one law and print a JSON summary")
    sim.add_argument("law", help=f"law key: {', '.join(LAWS)}")
    sim.add_argument("--q0", nargs=3, type=number, metavar=("X", "Y", "THETA"), required=True,
                     help="initial pose: x, y (m) and heading theta (rad); numbers or expressions like pi/2")
    sim.add_argument("--goal", nargs=3, type=number, metavar=("X", "Y", "THETA"), default=(0.0, 0.0, 0.0),
                     help="goal pose (default: 0 0 0)")
    sim.add_argument("--reference", choices=("heating", "oscillator"),
                     help="desired-velocity generator of a chapter-4 law: heating (4.4, the default) or "
                          "oscillator (4.8)-(4.9)")
    sim.add_argument("--set", dest="params", action="append", type=_assignment, default=[], metavar="NAME=VALUE",
                     help="a law parameter by its thesis name (repeatable), e.g. --set k1=2; "
                          "`python -m pputils params LAW` lists them")
    sim.add_argument("--t-final", type=number, metavar="SECONDS",
                     help="simulated time (default: the law's, from its thesis figure)")
    sim.add_argument("--csv", metavar="FILE", help="write t,x,y,theta,v,omega and the law's coordinates")
    fig = sub.add_parser("figures", help="write every figure of the thesis chapters (Figs 2.1-5.6, with their extras) as PNG; the figures of chapters 7-8 are drawn by their notebooks from the sweep data")
    fig.add_argument("--out", required=True, metavar="DIR", help="folder for the PNG files (created if missing)")
    fig.add_argument("--only", nargs="*", metavar="FIG", help="figure numbers, e.g. 3.10 4.1")
    _add_discovery(sub)
    _add_sweep_parser(sub)
    chk = sub.add_parser("check", help="the book's verification of a law: Lyapunov claim, bounds, convergence (JSON; "
                                       "exit status 1 when the law fails a check)")
    chk.add_argument("law", help=f"law key ({', '.join(LAWS)}) or FILE.py:NAME, a custom_law in a file of yours")
    chk.add_argument("--states", type=int, default=None, help="sampled states of the Lyapunov check (default 2000)")
    chk.add_argument("--starts", type=int, default=None, help="sampled starts of the bounds and convergence (default 200)")
    chk.add_argument("--seed", type=int, default=None, help="seed of the states and starts")
    chk.add_argument("--reference", choices=("heating", "oscillator"), help="generator of a chapter-4 law")
    return parser


def load_law(text: str):
    """The law of ``text``: a registry key, or ``path/to/file.py:name``, a :func:`pputils.custom_law` there.

    Parameters
    ----------
    text : str
        ``"3.16"`` or ``"my_laws.py:law"`` (the file is run as a module, the attribute read).

    Returns
    -------
    str or Law
        The key, or the file's law.

    Raises
    ------
    ValueError
        A missing file or attribute, or an attribute that is not a law.
    """
    path, sep, name = text.strip().rpartition(":")
    if not sep or not path.endswith(".py"):
        return text.strip()
    import importlib.util
    import os
    from .registry import Law
    if not os.path.isfile(path):
        raise ValueError(f"no file {path!r} (FILE.py:NAME names a custom_law in a Python file)")
    spec = importlib.util.spec_from_file_location(f"_pputils_check_{os.path.basename(path)[:-3]}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    law = getattr(module, name, None)
    if not isinstance(law, Law):
        raise ValueError(f"{path} has no law named {name!r} (a module attribute made by pputils.custom_law); "
                         f"got {law!r:.80}")
    return law


def _add_discovery(sub) -> None:
    """The ``laws`` and ``params`` subcommands."""
    laws = sub.add_parser("laws", help="list every law: key, title, family, references, bounded coordinates")
    laws.add_argument("--json", action="store_true", help="print the list as JSON instead of a table")
    par = sub.add_parser("params", help="a law's parameters with their defaults for a start, meanings and equations")
    par.add_argument("law", help=f"law key: {', '.join(LAWS)}")
    par.add_argument("--q0", nargs=3, type=number, metavar=("X", "Y", "THETA"), default=(-1.0, -1.0, 0.0),
                     help="initial pose the defaults are resolved for (some depend on it, e.g. rho0_r = 2 r(0)); "
                          "default: -1 -1 0")
    par.add_argument("--goal", nargs=3, type=number, metavar=("X", "Y", "THETA"), default=(0.0, 0.0, 0.0),
                     help="goal pose (default: 0 0 0)")
    par.add_argument("--reference", choices=("heating", "oscillator"),
                     help="for a chapter-4 law: the generator whose defaults to show (default: heating)")
    par.add_argument("--json", action="store_true", help="print the parameters as JSON instead of text")


def _laws_command(args) -> int:
    rows = {key: {"title": law.title, "family": law.family, "references": list(law.references),
                  "bounded": list(law.bounded_coordinates()), "equations": dict(law.equations)}
            for key, law in LAWS.items()}
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max(len(k) for k in rows)
    print(f"{'key':<{width}}  {'family':<6}  {'references':<19}  {'bounded':<9}  title")
    for key, row in rows.items():
        print(f"{key:<{width}}  {row['family']:<6}  {', '.join(row['references']):<19}  "
              f"{', '.join(row['bounded']) or '-':<9}  {row['title']}")
    return 0


def _params_command(args) -> int:
    try:
        law = get_law(args.law)
        if args.json:
            items = law.parameters(args.q0, args.reference, args.goal)
            print(json.dumps({p.name: {"value": p.value, "default": p.default, "meaning": p.meaning,
                                       "equation": p.equation, "from_start": p.from_start} for p in items},
                             indent=2))
        else:
            print(law.parameter_table(args.q0, args.reference, args.goal))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


# ----------------------------------------------------------------------------- sweep (pputils.beyond.sweep, Dask)

def _grid_values(text: str) -> tuple[str, list]:
    """NAME=V1,V2,... for ``sweep --grid``; ``none`` or ``off`` switches the effect off (null in a spec)."""
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise argparse.ArgumentTypeError(f"--grid takes NAME=V1,V2,..., got {text!r}")
    out = [None if v.strip().lower() in ("none", "off") else number(v) for v in values.split(",")]
    return name.strip(), out


def _add_sweep_parser(sub) -> None:
    sw = sub.add_parser("sweep", help="run a grid / Monte Carlo sweep on the robot model (Dask), write Parquet")
    sw.add_argument("--spec", metavar="FILE", help="sweep spec as JSON (see pputils.beyond.sweep); else --law ...")
    sw.add_argument("--law", help=f"law key (with --grid/--set instead of --spec): {', '.join(LAWS)}")
    sw.add_argument("--reference", choices=("heating", "oscillator"),
                    help="desired-velocity generator of a chapter-4 law (default: heating)")
    sw.add_argument("--set", dest="params", action="append", type=_assignment, default=[], metavar="NAME=VALUE",
                    help="fixed law parameter")
    sw.add_argument("--robot", dest="robot", action="append", type=_assignment, default=[], metavar="NAME=VALUE",
                    help="fixed robot attribute (pputils.beyond.robot.Robot), e.g. control_period=0.01")
    sw.add_argument("--grid", action="append", type=_grid_values, default=[], metavar="NAME=V1,V2",
                    help="swept robot attribute or law parameter; none (or off) switches a robot effect off: no "
                         "limit for wheel_speed_max, omega_max, accel_max, speed_scale, continuous control for "
                         "control_period, 0 for delay, tau, noise_xy, noise_theta, noise; speed_scale, noise "
                         "shorthands")
    sw.add_argument("--starts", type=int, default=16, help="number of seeded random feasible starts (default: 16)")
    sw.add_argument("--seed", type=int, default=0, help="seed of the random starts and of the sensor noise (default: 0)")
    sw.add_argument("--t-final", type=number, metavar="SECONDS", help="simulated time of each run (default: the law's)")
    sw.add_argument("--goal-tol", type=number, default=1e-3,
                    help="measured goal error at which the controller stops (default: 1e-3)")
    sw.add_argument("--out", required=True, metavar="DIR",
                    help="Parquet dataset (a directory, one part per task, written as tasks end; spec and versions "
                         "in its metadata); rerunning with the same --out skips the parts already there")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler (default: a local cluster)")
    sw.add_argument("--workers", type=int, default=2, help="workers of the local cluster")
    sw.add_argument("--serial", action="store_true", help="no Dask: run in this process")
    sw.add_argument("--max-work", type=int, default=None, metavar="POSE_STEPS",
                    help="budget of the whole sweep in pose-steps, checked before it runs (default: "
                         "pputils.beyond.sweep.SWEEP_MAX_WORK = 5.1e8, ~4 min on 2 cores)")


def _sweep_spec(args) -> dict:
    if args.spec:
        with open(args.spec) as fh:
            return json.load(fh)
    if not args.law:
        raise ValueError("sweep needs --spec FILE or --law LAW")
    case = {"law": args.law, "params": dict(args.params)}
    if args.reference:
        case["reference"] = args.reference
    spec = {"cases": [case], "grid": dict(args.grid), "starts": {"n": args.starts, "seed": args.seed},
            "robot": dict(args.robot), "goal_tol": args.goal_tol, "seed": args.seed}
    if args.t_final is not None:
        spec["t_final"] = args.t_final
    return spec


def _sweep_main(args) -> int:
    from .beyond import sweep  # Dask and pyarrow only when needed
    try:
        spec = _sweep_spec(args)
        table, meta = sweep.run_sweep(spec, scheduler=args.scheduler, workers=args.workers, serial=args.serial,
                                      max_work=args.max_work, out=args.out)
    except (ValueError, OSError, json.JSONDecodeError) as exc:
        return _fail(f"error: {exc}", 2)
    except KeyboardInterrupt:
        return _fail(f"interrupted: the finished tasks are in {args.out}; rerun the same command to resume", 130)
    print(json.dumps({k: meta[k] for k in ("n_tasks", "n_resumed", "n_rows", "mode", "workers", "wall_s")}
                     | {"out": args.out}, indent=2))
    return 0


def write_csv(res, path: str) -> None:
    """Write a run's trajectory as CSV (10 significant digits).

    Parameters
    ----------
    res : SimulationResult
        The run.
    path : str
        The file to write.
    """
    names = ["t", "x", "y", "theta", "v", "omega", *res.coords]
    cols = [res.t, res.x, res.y, res.theta, res.v, res.omega, *res.coords.values()]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*cols):
            w.writerow([f"{value:.10g}" for value in row])


def strict_json(obj, notes: list[str], path: str = ""):
    """``obj`` with numpy scalars as Python numbers and non-finite floats as None (their paths go to ``notes``).

    Parameters
    ----------
    obj : object
        A summary: dicts, lists, tuples, numbers, strings, None.
    notes : list of str
        Receives one line per value replaced.
    path : str
        Where ``obj`` sits in the summary (for the notes).

    Returns
    -------
    object
        What :func:`json.dumps` with ``allow_nan=False`` accepts.

    Examples
    --------
    >>> notes = []
    >>> strict_json({"a": float("nan"), "b": [1.0, float("inf")]}, notes)
    {'a': None, 'b': [1.0, None]}
    >>> notes
    ['a is nan, printed as null', 'b[1] is inf, printed as null']
    """
    if isinstance(obj, dict):
        return {k: strict_json(v, notes, f"{path}.{k}" if path else str(k)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict_json(v, notes, f"{path}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        if not math.isfinite(obj):
            notes.append(f"{path} is {float(obj)}, printed as null")
            return None
        return float(obj)
    return obj


def _print_json(summary: dict, caught: list) -> None:
    notes: list[str] = []
    out = strict_json(summary, notes)
    if notes:
        out["notes"] = notes
    messages = list(dict.fromkeys(f"{w.category.__name__}: {' '.join(str(w.message).split())}" for w in caught))
    if messages:
        out["warnings"] = messages
    print(json.dumps(out, indent=2, allow_nan=False))


def _fail(message: str, status: int) -> int:
    print(" ".join(str(message).split()), file=sys.stderr)  # one line
    return status


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 success, 1 simulation failure, 2 bad input).

    Parameters
    ----------
    argv : list of str, optional
        Words after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success (JSON on stdout), 1 when a simulation crossed a bound or could not
        continue, 2 for bad input (unknown law, bad number, unwritable file). Every failure
        prints one line on stderr; none prints a traceback.
    """
    argv = protect_negatives(list(sys.argv[1:] if argv is None else argv))
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a parse error (2, one line already printed)
        return int(exc.code or 0)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            return _run(args, caught)
    except BrokenPipeError:  # stdout closed early (| head)
        return 1
    except Exception as exc:  # noqa: BLE001 - the contract: one line, never a traceback
        return _fail(f"internal error: {type(exc).__name__}: {exc}", 1)


def _run(args, caught: list) -> int:
    if args.command == "laws":
        return _laws_command(args)
    if args.command == "params":
        return _params_command(args)
    if args.command == "sweep":
        return _sweep_main(args)
    if args.command == "check":
        from .verification.check import check  # sympy only when needed
        given = {k: v for k, v in (("n_states", args.states), ("n_starts", args.starts), ("seed", args.seed))
                 if v is not None}
        try:
            report = check(load_law(args.law), reference=args.reference, **given)
        except ValueError as exc:
            return _fail(f"error: {exc}", 2)
        except SimulationError as exc:
            return _fail(f"simulation error: {exc}", 1)
        _print_json(report.to_dict(), caught)
        return 0 if report.passed else 1
    if args.command == "figures":
        from . import figures  # matplotlib only when needed
        try:
            written = figures.write_all(args.out, only=args.only)
        except ValueError as exc:
            return _fail(f"error: {exc}", 2)
        except OSError as exc:
            return _fail(f"error: cannot write figures to {args.out}: {exc.strerror or exc}", 2)
        _print_json({"written": written}, caught)
        return 0
    params = dict(args.params)
    try:
        res = simulate(args.law.strip(), args.q0, t_final=args.t_final, goal=args.goal, reference=args.reference, **params)
    except ValueError as exc:
        return _fail(f"error: {exc}", 2)
    except SimulationError as exc:
        return _fail(f"simulation error: {exc}", 1)
    if args.csv:
        try:
            write_csv(res, args.csv)
        except (OSError, ValueError) as exc:  # ValueError: a path with a NUL byte
            reason = getattr(exc, "strerror", None) or exc
            return _fail(f"error: cannot write {args.csv}: {reason}", 2)
    _print_json(res.summary(), caught)
    return 0
