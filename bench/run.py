"""Benchmarks of issue 7, in one run: ``python -m bench.run`` (or ``make bench``).

Prints a table and writes ``book/data/bench.json`` and ``book/data/bench.md`` (the
appendix shows the latter), with the machine noted. All times are wall-clock medians
over ``--repeats`` runs (the build and nbval: one run each; the simulate section: three times
as many rounds, its three contenders called in turn in each).

Sections
    simulate   every law at its thesis settings (q0 = (-1, -1, 0)): pputils.simulate,
               a plain hand-written solve_ivp of the same closed loop and python-control's
               input_output_response, same method and tolerances; "agree" is the largest
               world-pose difference from pputils over the output grid.
    accuracy   integrator candidates per law against a DOP853 rtol 1e-12 reference.
    widget     one slider change of the Fig. 3.10 live explorer, in place (new) and as a new figure (old);
               "kernel": the same change sent by a client to a real kernel (jupyter_client, inline
               backend, explorer built in an earlier cell) until the new PNG comes back.
    batch      simulate_batch throughput for 1, 100 and 10,000 poses of 20 s.
    build      clean ``make book`` and the nbval step of the test script (skipped with
               ``--no-build``, or reported "not measured" when the .venv is missing).

Targets (2-core machine): simulate <= 20 ms, widget <= 100 ms (issue 12), 10,000 x 20 s <= 10 s,
build <= 5 min, test command <= 15 min.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import pputils
from bench import accuracy, baselines  # run as `python -m bench.run` from the project root
from pputils.simulation import ATOL, ATOL_POS, SimulationError, prepare

ROOT = Path(__file__).resolve().parents[1]

Q0 = (-1.0, -1.0, 0.0)
TARGETS = {"simulate_ms": 20.0, "widget_ms": 100.0, "batch_10000_s": 10.0, "build_s": 300.0, "test_s": 900.0}


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import matplotlib
    import scipy
    info = {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "matplotlib": matplotlib.__version__, "platform": platform.platform()}
    try:
        import control
        info["control"] = control.__version__
    except ImportError:
        info["control"] = "not installed"
    try:
        info["load_average_at_start"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    return info


def median_time(fn, repeats: int) -> tuple[float, object]:
    return accuracy.timed(fn, repeats)


def cases() -> list[tuple[str, str | None]]:
    return pputils.registry.cases()


# ----------------------------------------------------------------------------- sections

def bench_simulate(repeats: int) -> list[dict]:
    """pputils.simulate beside the hand-written solve_ivp and python-control, timed in turn
    (:func:`bench.accuracy.interleaved`, three times ``repeats`` rounds: one call takes milliseconds)."""
    rows = []
    for key, ref in cases():
        res = pputils.simulate(key, Q0, reference=ref)
        method, rtol = res.extra.get("method", "LSODA"), res.extra.get("rtol", 1e-8)
        atol = res.extra.get("atol", ATOL)
        s = prepare(key, Q0, reference=ref)
        atol_vec = np.full(s.y0.shape, atol)
        atol_vec[:2] = min(ATOL_POS, atol)
        t = res.t
        mine = np.array([res.x, res.y, res.theta])
        row = {"law": key, "reference": ref, "method": method, "rtol": rtol,
               "status": res.status, "t_end": float(t[-1]), "nfev": res.nfev}
        fns = {"simulate": lambda: pputils.simulate(key, Q0, reference=ref),
               "solve_ivp": lambda: baselines.run_solve_ivp(s, t, method, rtol, atol_vec),
               "events": lambda: baselines.run_solve_ivp_events(s, t, method, rtol, atol_vec),
               "control": lambda: baselines.run_control(s, t, method, rtol, atol_vec)}
        for name in ("solve_ivp", "events", "control"):   # a baseline that fails is reported, not hidden
            try:
                fns[name]()
            except Exception as exc:
                row[f"{name}_ms"], row[f"{name}_agree"] = float("nan"), float("nan")
                row[f"{name}_error"] = f"{type(exc).__name__}: {exc}"[:120]
                del fns[name]
        for name, (wall, cpu, out) in accuracy.interleaved(fns, 3 * repeats).items():
            row[f"{name}_ms"], row[f"{name}_cpu_ms"] = 1e3 * wall, 1e3 * cpu
            if name != "simulate":   # simulate's last sample is its stop; solve_ivp's events add none
                k = min(out.shape[1], mine.shape[1]) - 1
                row[f"{name}_agree"] = float(np.max(np.abs(out[:, :k] - mine[:, :k])))
                if abs(out.shape[1] - mine.shape[1]) > 1:
                    row[f"{name}_error"] = f"{out.shape[1]} samples, simulate {mine.shape[1]}"
        for name in ("solve_ivp", "events"):
            if f"{name}_cpu_ms" in row:
                row[f"ratio_{name}"] = row["simulate_cpu_ms"] / row[f"{name}_cpu_ms"]
        rows.append(row)
        print(f"  simulate {key:6s} {str(ref):10s} {row['simulate_ms']:7.1f} ms  solve_ivp {row['solve_ivp_ms']:7.1f} ms"
              f"  control {row['control_ms']:7.1f} ms", flush=True)
    return rows


def bench_widget(repeats: int) -> dict:
    """One slider change of the Fig. 3.10 live explorer: the new in-place path beside the old one.

    new       ``widgets.explore(fig_3_10, ...)``, one ``k2`` slider change: simulate, update the
              kept figure's artists, draw them on its kept frame (the views hold), render its PNG
              into the ``ipywidgets.Image`` (what the kernel does; sending the bytes to the browser
              is not included).
    new_full  the same change when a view must change: the whole kept figure is drawn.
    old       what the explorer did before: a new ``fig_3_10`` figure and its PNG as the inline
              backend renders it (``savefig``, tight box, 90 dpi).
    old_draw  the previous benchmark's definition: a new figure + ``canvas.draw()`` (no PNG).
    """
    import matplotlib
    matplotlib.use("Agg")
    import io

    import matplotlib.pyplot as plt
    try:
        from pputils import figures
        from pputils.interactive import widgets
        fig_fn = figures.fig_3_10
    except (ImportError, AttributeError):
        return {"what": "not measured: pputils.figures.fig_3_10 is missing", "ms": float("nan")}
    counter = iter(range(10**6))

    def value() -> float:
        return 20.0 + 1e-6 * next(counter)  # a new value each time, as a slider would give (no cache hit)

    def old_draw():
        fig = fig_fn(k2=value())
        fig.canvas.draw()
        plt.close(fig)

    def old():
        fig = fig_fn(k2=value())
        fig.savefig(io.BytesIO(), format="png", dpi=90, bbox_inches="tight")
        plt.close(fig)

    box = widgets.explore(fig_fn, k2=(1.0, 40.0, 1e-6, 20.0))
    slider = box.children[0].children[0]

    def new():
        slider.value = value()
        assert box.children[2].value[:4] == b"\x89PNG"

    def new_full():   # a move after which a view must change: the whole figure is drawn (no blit)
        box.figure_state["fig"]._pp_frame = None
        new()

    out = {"what": "Fig. 3.10 live explorer, one k2 slider change: simulate 3.16 + update the kept figure "
                   "in place, its data drawn on its kept frame + PNG (new) / new figure + PNG (old)"}
    for name, fn in (("old_draw", old_draw), ("old", old), ("new", new), ("new_full", new_full)):
        fn()  # warm-up: imports, fonts, first layout
        sec, _ = median_time(fn, repeats)
        out[f"{name}_ms"], out[f"{name}_cpu_ms"] = 1e3 * sec, 1e3 * accuracy.LAST_CPU[0]
    plt.close("all")
    out["ms"], out["cpu_ms"] = out["new_ms"], out["new_cpu_ms"]
    out["kernel_ms"] = bench_widget_kernel(repeats)
    return out


#: the explorer as chapter 3 builds it, in its own cell (its figure goes through the inline backend)
KERNEL_SETUP = """
from pputils import figures
from pputils.interactive import widgets
box = widgets.explore(figures.fig_3_10, k2=(1.0, 40.0, 1e-6, 20.0))
box
"""


def bench_widget_kernel(repeats: int) -> float:
    """Median ms from a ``k2`` change, sent as JupyterLab sends it (a comm ``update`` of the
    slider's model), to the message that carries the explorer's new PNG, in a python3 kernel."""
    from jupyter_client.manager import start_new_kernel

    km, kc = start_new_kernel(kernel_name="python3", cwd=str(ROOT / "book"))

    def run(code: str) -> list[dict]:
        msg_id, outs = kc.execute(code), []
        while True:
            msg = kc.get_iopub_msg(timeout=300)
            if msg["parent_header"].get("msg_id") == msg_id:
                if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
                    return outs
                outs.append(msg)

    try:
        errors = [m["content"]["evalue"] for m in run(KERNEL_SETUP) if m["msg_type"] == "error"]
        if errors:
            raise RuntimeError(errors)
        ids = [m for m in run("print(box.children[0].children[0].model_id, box.children[2].model_id)")
               if m["msg_type"] == "stream"][0]["content"]["text"].split()
        slider, image = ids
        times = []
        # k2 = 10, 11, ...: a figure that differs each time (an identical PNG would send no message);
        # the first change warms up (fonts, first layout)
        for i in range(min(repeats, 29) + 1):
            msg = kc.session.msg("comm_msg", {"comm_id": slider, "data": {
                "method": "update", "state": {"value": 10.0 + i}, "buffer_paths": []}})
            t0 = time.perf_counter()
            kc.shell_channel.send(msg)
            while True:
                m = kc.get_iopub_msg(timeout=60)
                c = m["content"]
                if m["msg_type"] == "comm_msg" and c.get("comm_id") == image and m["buffers"]:
                    break
                if m["msg_type"] == "error" or (m["msg_type"] == "comm_msg" and "Error" in json.dumps(c.get("data"))):
                    raise RuntimeError(f"the explorer failed: {c}")
            times.append(time.perf_counter() - t0)
        return 1e3 * float(np.median(times[1:]))
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def poses(key: str, ref, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    out: list = []
    while len(out) < n:
        q = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-math.pi, math.pi, n)])
        for qq in q:
            try:
                prepare(key, qq, reference=ref)
            except ValueError:
                continue
            out.append(qq)
    return np.array(out[:n])


def bench_batch(laws, sizes=(1, 100, 10_000), t_final: float = 20.0) -> list[dict]:
    from pputils.verification.batch import MAX_WORK, simulate_batch
    rows = []
    for key, ref in laws:
        for n in sizes:
            q = poses(key, ref, n)
            t0, c0 = time.perf_counter(), time.process_time()
            # the default budget (MAX_WORK) refuses the 10,000-pose batch, split in chunks by its users;
            # the benchmark measures one batch of that size: its budget scales with the poses
            try:
                b, note = simulate_batch(key, q, t_final=t_final, reference=ref, max_work=max(MAX_WORK, 2_000 * n)), ""
            except SimulationError as exc:  # a stiff pose stalls the batch: time and statuses of what ran
                b, note = exc.result, str(exc)[:160]
            sec, cpu = time.perf_counter() - t0, time.process_time() - c0
            statuses = {str(k): int(v) for k, v in zip(*np.unique(b.status, return_counts=True))}
            rows.append({"law": key, "reference": ref, "n": n, "t_final": t_final, "s": sec, "cpu_s": cpu,
                         "per_trajectory_ms": 1e3 * sec / n, "status": statuses, "note": note})
            print(f"  batch {key:6s} {str(ref):10s} N={n:6d} {sec:8.3f} s", flush=True)
    return rows


def _make(target: str, timeout: float) -> dict:
    t0 = time.perf_counter()
    proc = subprocess.run(["make", target], cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    return {"s": time.perf_counter() - t0, "ok": proc.returncode == 0, "tail": proc.stdout[-400:] + proc.stderr[-400:]}


def bench_build() -> dict:
    venv = ROOT / ".venv" / "bin"
    if not (venv / "jupyter-book").exists():
        return {"book": {"s": None, "note": "not measured: .venv/bin/jupyter-book missing (run `make venv` first)"},
                "nbval": {"s": None, "note": "not measured: .venv missing"}}
    subprocess.run(["rm", "-rf", str(ROOT / "_build")], check=False)
    out = {"book": _make("book", 1800)}
    t0 = time.perf_counter()
    # what the test command runs after the build: the build's executed copies against the saved outputs
    proc = subprocess.run([str(venv / "pytest"), "-p", "no:cacheprovider", "-q", "--nbval-saved-run",
                           str(ROOT / "_build" / "jupyter_execute"), "book"],
                          cwd=ROOT, capture_output=True, text=True, timeout=1800)
    out["nbval"] = {"s": time.perf_counter() - t0, "ok": proc.returncode in (0, 5), "tail": proc.stdout[-400:]}
    return out


# ----------------------------------------------------------------------------- report

def _f(x, fmt=".1f") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return format(x, fmt)


def markdown(report: dict) -> str:
    m = report["machine"]
    lines = [f"Machine: {m['cpu']}, {m['cores']} cores; Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
             f"matplotlib {m['matplotlib']}, python-control {m['control']}. Load average at start: "
             f"{m.get('load_average_at_start', '?')}. Wall-clock medians of {report['repeats']} runs.", ""]
    lines += ["pputils.simulate and the hand-written versions are timed in turn (one call of each per round, "
              f"{3 * report['repeats']} rounds); times are CPU milliseconds, ratios are simulate's CPU time over "
              "the other's. *solve_ivp* integrates the closed loop up to simulate's stop time with no checks; "
              "*with events* adds the terminal events that stop simulate (at rest at the goal, the singular point, "
              "each bound) and runs over the whole horizon.", ""]
    lines += ["| law | reference | method, rtol | pputils.simulate | solve_ivp | ratio | with events | ratio "
              "| python-control | max pose diff. solve_ivp / with events / control |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in report["simulate"]:
        lines.append(f"| {r['law']} | {r['reference'] or '–'} | {r['method']}, {r['rtol']:.0e} "
                     f"| {_f(r.get('simulate_cpu_ms'))} | {_f(r.get('solve_ivp_cpu_ms'))} "
                     f"| {_f(r.get('ratio_solve_ivp'), '.2f')} | {_f(r.get('events_cpu_ms'))} "
                     f"| {_f(r.get('ratio_events'), '.2f')} | {_f(r.get('control_cpu_ms'))} "
                     f"| {_f(r.get('solve_ivp_agree'), '.1e')} / {_f(r.get('events_agree'), '.1e')} "
                     f"/ {_f(r.get('control_agree'), '.1e')} |")
    w = report.get("widget")
    if w:
        lines += ["", f"Widget update ({w['what']}): {_f(w['ms'])} ms, CPU {_f(w.get('cpu_ms'))} ms "
                      f"(target {TARGETS['widget_ms']:g} ms)"
                  + (f"; when a view must change (the whole figure drawn) {_f(w['new_full_ms'])} ms"
                     if "new_full_ms" in w else "")
                  + (f"; old path {_f(w['old_ms'])} ms (CPU {_f(w.get('old_cpu_ms'))} ms), "
                     f"new figure + draw only {_f(w['old_draw_ms'])} ms." if "old_ms" in w else ".")
                  + (f" In a real kernel (a client's slider change to the new PNG's message): "
                     f"{_f(w['kernel_ms'])} ms." if "kernel_ms" in w else "")]
    if report.get("batch"):
        lines += ["", "| batch law | poses | 20 s each, total (s) | CPU (s) | per trajectory (ms) | statuses |",
                  "|---|---|---|---|---|---|"]
        for r in report["batch"]:
            status = ", ".join(f"{k} {v}" for k, v in r["status"].items())
            lines.append(f"| {r['law']} {r['reference'] or ''} | {r['n']} | {_f(r['s'], '.3f')} "
                         f"| {_f(r.get('cpu_s'), '.3f')} | {_f(r['per_trajectory_ms'], '.2f')} | {status} |")
        lines += [f"\n{r['law']}, {r['n']} poses: {r['note']}" for r in report["batch"] if r.get("note")]
    b = report.get("build")
    if b:
        for name, label in (("book", "clean `make book`"), ("nbval", "nbval of the book")):
            e = b[name]
            lines.append("")
            lines.append(f"{label}: " + (f"{e['s']:.0f} s" + ("" if e.get("ok") else " (FAILED)") if e.get("s") else e["note"]))
    if report.get("accuracy"):
        lines += ["", "Integrator candidates (error: max world-pose difference from DOP853 rtol 1e-12):", "",
                  "| law | reference | method | rtol | time (ms) | error | nfev |", "|---|---|---|---|---|---|---|"]
        for r in report["accuracy"]:
            lines.append(f"| {r['law']} | {r['reference'] or '–'} | {r['method']} | {r['rtol']:.0e} | {_f(r['ms'])} "
                         f"| {_f(r['err'], '.1e')} | {r['nfev']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.run", description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-build", action="store_true", help="skip the site build and nbval timings")
    ap.add_argument("--no-accuracy", action="store_true", help="skip the integrator study")
    ap.add_argument("--quick", action="store_true", help="batch sizes 1 and 100 only")
    ap.add_argument("--only", choices=["widget", "check"], help="run one section and print it (no files written)")
    ap.add_argument("--out", default=str(ROOT / "book" / "data"))
    args = ap.parse_args(argv)
    report = {"machine": machine(), "repeats": args.repeats, "targets": TARGETS}
    if args.only:
        from bench import check  # issue 26: check of a wrapped (3.16c), target 10 s
        print(json.dumps((bench_widget if args.only == "widget" else check.bench_check)(args.repeats), indent=1))
        return 0
    print("== simulate", flush=True)
    report["simulate"] = bench_simulate(args.repeats)
    print("== widget", flush=True)
    report["widget"] = bench_widget(args.repeats)
    print("== batch", flush=True)
    sizes = (1, 100) if args.quick else (1, 100, 10_000)
    report["batch"] = bench_batch([("3.3", None), ("3.16c", None), ("4.23", "heating")], sizes)
    if not args.no_accuracy:
        print("== accuracy", flush=True)
        report["accuracy"] = accuracy.study(cases(), repeats=max(1, args.repeats // 2))
    if not args.no_build:
        print("== build", flush=True)
        report["build"] = bench_build()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(report, indent=1, default=str))
    md = markdown(report)
    (out / "bench.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
