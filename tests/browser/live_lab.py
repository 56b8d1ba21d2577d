"""The live path of a reader: JupyterLab on localhost, a chapter run in a real kernel, a slider moved.

Run by ``scripts/browser.sh`` (so by ``make test``) with the network off, like the site checks::

    unshare -n sh -c 'ip link set lo up && .venv/bin/pytest tests/browser/live_lab.py'

What it does, as a student would after ``make lab``: start JupyterLab (token, no browser,
127.0.0.1, copies of the book's notebooks in a temporary folder so the checkout is never
written), open them in Debian's chromium and

* every notebook, one after the other: opened without running, the prose is rendered MyST with its
  computed numbers (saved in the markdown cells with the outputs) and figure numbers, the
  exercises' solutions are collapsed. Chapter 3, saved unchanged once its kernel has started, is the
  same bytes (``git status`` stays clean after a session). Every chapter and the own-law page are then run whole (*Run
  All*): no cell fails, the kernel re-evaluates every number of the prose and the page reads the
  same. The appendices and the other pages are opened with no kernel and read only (the book build executes
  every notebook once, and nbval compares that run with the saved outputs). Then one control of
  each live explorer (33 in chapters 2-5) is moved with the keyboard and its figure changes (the
  explorer was built in an earlier cell: the inline backend's end-of-cell handling is crossed, as a
  student crosses it);
* chapter 3, explorer of Fig 3.3: ``k2`` typed, the figure changes; ``k3 = 0.5``, which (3.6)
  forbids, shows the error message.

This is the only test that moves every explorer in a real kernel (it replaced a kernel-driven
one of ``tests/test_widgets.py`` that did the same without a browser).
"""
from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "book" / "ch3_polar.ipynb"
#: the explorer under test: the cell that calls widgets.explore(figures.fig_3_3, ...)
EXPLORER_CALL = "widgets.explore(figures.fig_3_3"
#: generous limits (the machine may be busy): kernel start + cells, and one redraw
RUN_TIMEOUT_MS = 180_000
REDRAW_TIMEOUT_MS = 90_000


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _explorer_index() -> int:
    cells = json.loads(NOTEBOOK.read_text())["cells"]
    hits = [i for i, c in enumerate(cells) if c["cell_type"] == "code" and EXPLORER_CALL in "".join(c["source"])]
    assert len(hits) == 1, f"expected one cell calling {EXPLORER_CALL} in {NOTEBOOK.name}, found {len(hits)}"
    return hits[0]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab serving a copy of the chapter; yields (url, token)."""
    work = tmp_path_factory.mktemp("lab")
    book = work / "book"
    book.mkdir()
    for nb in NOTEBOOK.parent.glob("*.ipynb"):
        shutil.copy(nb, book / nb.name)
    settings = work / "settings" / "@jupyterlab" / "notebook-extension"
    settings.mkdir(parents=True)
    # every cell in the DOM (no virtual scrolling), so the test can find the explorer's cell
    (settings / "tracker.jupyterlab-settings").write_text(json.dumps({"windowingMode": "none"}))
    notify = work / "settings" / "@jupyterlab" / "apputils-extension"
    notify.mkdir(parents=True)
    (notify / "notification.jupyterlab-settings").write_text(json.dumps({"fetchNews": "false"}))
    port, token = _free_port(), secrets.token_hex(16)
    env = {**os.environ, "JUPYTER_CONFIG_DIR": str(work / "config"), "JUPYTER_RUNTIME_DIR": str(work / "runtime"),
           "JUPYTER_DATA_DIR": str(work / "data"), "JUPYTERLAB_SETTINGS_DIR": str(work / "settings"),
           "JUPYTERLAB_WORKSPACES_DIR": str(work / "workspaces"), "IPYTHONDIR": str(work / "ipython"),
           "MPLCONFIGDIR": str(work / "mpl")}
    cmd = [str(Path(sys.executable).with_name("jupyter")), "lab", "--no-browser", "--ip=127.0.0.1",
           f"--port={port}", "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={book}", "--LabApp.expose_app_in_browser=True",
           "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate", "--LabApp.extension_manager=readonly"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # CI containers run as root
        cmd.append("--allow-root")
    log = open(work / "lab.log", "w")
    proc = subprocess.Popen(cmd, cwd=book, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=5) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail(f"JupyterLab did not start:\n{(work / 'lab.log').read_text()[-3000:]}")
            time.sleep(0.5)
        yield url, token, book
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def _await_js(page, body: str, arg=None, timeout: float = RUN_TIMEOUT_MS):
    """Run the async JavaScript function ``body`` (one argument) in the page and return its result.
    Not ``page.evaluate`` of the async function itself: a promise that JupyterLab keeps pending for
    long (opening a notebook, shutting a kernel down on a busy machine) can be collected before
    Playwright gets its result ("Resulting promise was garbage collected"). The function is started,
    its outcome kept in ``window.ppCall``, and the page polled until it is there."""
    page.evaluate("([body, arg]) => { window.ppCall = undefined; (0, eval)('(' + body + ')')(arg).then("
                  " r => { window.ppCall = {ok: r === undefined ? null : r}; },"
                  " e => { window.ppCall = {error: String(e && e.stack || e)}; }); }", [body, arg])
    page.wait_for_function("window.ppCall !== undefined", timeout=timeout)
    outcome = page.evaluate("window.ppCall")
    assert "error" not in outcome, f"JupyterLab: {outcome['error'][:500]}"
    return outcome["ok"]


def _readout(cell, name: str):
    """The editable number next to slider ``name`` in ``cell``."""
    label = cell.page.locator("label.widget-label", has_text=re.compile(rf"^\s*{re.escape(name)}\s*$"))
    return cell.locator(".widget-slider").filter(has=label).locator(".widget-readout").first


def _figure_src(cell) -> str:
    return cell.locator(".jp-OutputArea-output img").first.get_attribute("src") or ""


def _is_figure(src: str) -> bool:
    """An image the kernel drew: a PNG data URI (display of a figure) or the blob URL of an
    ipywidgets Image (the live explorer renders its figure into one and updates it in place)."""
    return src.startswith(("data:image/png", "blob:"))


#: MyST that must never show as text in a rendered markdown cell
RAW_MYST = ("{glue", "{eval}", ":::{", "```{", ":label:", ":class:", "{numref}", "{cite}", "{ref}")


CHAPTERS = sorted(p.name for p in NOTEBOOK.parent.glob("*.ipynb"))
#: run whole in JupyterLab (*Run All*): every chapter and the page where a student writes a law. The
#: appendices, the part beyond the thesis, the API and citation pages are opened and read only: the
#: book build executes every notebook once, and nbval compares that run with the saved outputs
RUN_ALL = tuple(name for name in CHAPTERS if name.startswith("ch") or name == "own_law.ipynb")


@pytest.fixture(scope="module")
def lab_page(lab, browser):
    """One JupyterLab page for the notebooks opened one after the other (the app loads once)."""
    url, token, _ = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    foreign: list[str] = []
    page.on("request", lambda r: r.url.startswith((url, "data:", "blob:", "ws://127.0.0.1")) or foreign.append(r.url))
    # ?reset: not the workspace another test left (closing its chapter, edited by its kernel, would
    # ask "Save your work" in a modal dialog that takes every key and click of the tests below)
    page.goto(f"{url}/lab?reset&token={token}", wait_until="domcontentloaded")
    page.wait_for_function("window.jupyterapp && jupyterapp.started !== undefined", timeout=RUN_TIMEOUT_MS)
    _await_js(page, "async () => { await jupyterapp.started; await jupyterapp.restored; jupyterapp.shell.closeAll(); }")
    yield page, foreign
    page.close()


#: the JupyterLab tests in one process with one JupyterLab and one page (scripts/browser.sh: pytest-xdist
#: --dist loadgroup), beside the site checks: a second JupyterLab, browser and app load cost more CPU
#: than they save in time on 2 cores that the unit tests keep busy


@pytest.mark.parametrize("name", CHAPTERS)
@pytest.mark.xdist_group("lab")
def test_every_notebook_in_jupyterlab(lab, lab_page, name):
    """Each notebook as a student meets it in JupyterLab. Opened, before anything runs: the markdown is
    rendered MyST, every computed number of the prose shows its value (kept in the cell's metadata with
    the saved outputs, :func:`pputils.claims.inline.expression_results`), every figure reference its
    number, the solutions of the exercises are collapsed. For :data:`RUN_ALL`, after *Run All* the
    same, with the numbers evaluated by the kernel, no cell failed. Then one control of
    each live explorer is moved by the keyboard, in a later cell as far as the kernel is concerned,
    and its figure changes."""
    page, foreign = lab_page
    cells = json.loads((NOTEBOOK.parent / name).read_text())["cells"]
    prose = "".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    n_md = sum(c["cell_type"] == "markdown" for c in cells)
    # a notebook that is only read opens with no kernel ("Notebook (no kernel)" of the file browser)
    panel = _await_js(page, "async ([path, run]) => { const w = await jupyterapp.commands.execute('docmanager:open',"
                          " {path, kernel: {name: 'python3'}, kernelPreference: {shouldStart: run}});"
                          " await w.context.ready; window.ppOpened = w; return w.id; }",
                      [name, name in RUN_ALL])   # kept: a page without focus has no currentWidget
    md = f"#{panel} .jp-MarkdownCell .myst"   # this notebook's cells only
    page.wait_for_function(f"(() => {{ const m = [...document.querySelectorAll('{md}')];"
                           f" return m.length >= {n_md} && m.every(e => e.innerText.trim().length > 0); }})()",
                           timeout=RUN_TIMEOUT_MS)
    values = [e["result"]["data"]["text/plain"] for c in cells for e in c["metadata"].get("user_expressions", [])]
    links = re.findall(r"\[(Figure [^\]]+)\]\(#fig-", prose)   # their text checked by the book build
    try:
        opened = _read(page, panel, md, values + links)
        page.screenshot(path=str(SHOTS / f"lab_open_{Path(name).stem}.png"))
        # the API page's reference is written by Sphinx's autodoc (eval-rst blocks), which only the site
        # renders: JupyterLab shows each block as an unknown directive with its content; help() in a cell
        # shows the same docstrings. Any other unknown directive fails.
        assert opened["unknown"] == prose.count("```{eval-rst}"), f"{name}: {opened['unknown']} unknown directives"
        assert len(values) == prose.count("{eval}`"), f"{name}: an expression without its saved value"
        _assert_reads(name, "opened", opened, prose)

        if name in RUN_ALL:
            page.wait_for_function("(() => { const k = window.ppOpened.sessionContext.session?.kernel;"
                                   " return k && k.status === 'idle'; })()", timeout=RUN_TIMEOUT_MS)
        if name == NOTEBOOK.name:   # saved unchanged, as opened: the same bytes (git status stays clean)
            copy = lab[2] / name
            before = copy.stat().st_mtime_ns
            _await_js(page, "async () => { await window.ppOpened.context.save(); }")
            deadline = time.monotonic() + 30
            while copy.stat().st_mtime_ns == before and time.monotonic() < deadline:
                time.sleep(0.2)
            assert copy.stat().st_mtime_ns != before, "JupyterLab did not save the notebook"
            assert copy.read_bytes() == NOTEBOOK.read_bytes(), "JupyterLab rewrote the notebook on save"
        explorers = [i for i, c in enumerate(cells) if c["cell_type"] == "code" and "explore(" in "".join(c["source"])]
        errors = page.locator(f"#{panel} .jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr'],"
                              f" #{panel} [data-mime-type='application/vnd.jupyter.error']")
        assert name in RUN_ALL or not explorers, f"{name} has explorers: add it to RUN_ALL"
        if name in RUN_ALL:
            # Run All: the kernel evaluates every cell and every expression of the prose again
            page.evaluate("(id) => { window.ppDone = undefined; jupyterapp.commands.execute('notebook:run-all-cells',"
                          " {semanticWidget: id}).then(r => { window.ppDone = r; }); }", panel)
            page.wait_for_function("window.ppDone !== undefined", timeout=6 * RUN_TIMEOUT_MS)
            assert errors.count() == 0, f"{name}: a cell failed: {errors.first.inner_text()[:500]}"
            ran = _read(page, panel, md, values + links)
            page.screenshot(path=str(SHOTS / f"lab_run_all_{Path(name).stem}.png"))
            _assert_reads(name, "after Run All", ran, prose)
            assert ran["unknown"] == opened["unknown"]

        dead = []
        for index in explorers:
            cell = page.locator(f"#{panel} .jp-Notebook .jp-Cell").nth(index)
            if (problem := _move_first_control(page, cell)) is not None:
                dead.append(f"cell {index}: {problem}")
        assert not dead, f"{name}: explorers that did not answer: {dead}"
        if name == NOTEBOOK.name:
            _infeasible_value_is_explained(page, panel)
        assert not foreign, f"requests left 127.0.0.1: {foreign[:5]}"
    finally:
        _await_js(page, "async () => { const w = window.ppOpened; await w.sessionContext.shutdown(); w.dispose(); }")


SHOTS = Path(os.environ.get("PP_SHOTS", ROOT / "_build" / "screenshots"))
SHOTS.mkdir(parents=True, exist_ok=True)


def _read(page, panel: str, md: str, wanted: list[str]) -> dict:
    """What the notebook's rendered markdown shows, once every text of ``wanted`` is there (the
    expressions' values come after the markdown, one by one) or a minute has passed. The values are
    looked for in the text content, collapsed solutions included (their numbers are rendered, only
    not shown until the student opens them); ``texts`` is what is visible."""
    deadline = time.monotonic() + 60
    while True:
        texts = page.locator(md).all_inner_texts()
        content = "\n".join(page.locator(md).all_text_contents())
        missing = [v for v in wanted if v not in content]
        if not missing or time.monotonic() > deadline:
            break
        page.wait_for_timeout(250)
    box = page.locator(f"#{panel}")
    return {"texts": texts, "missing": missing,
            "unknown": box.get_by_text("Unknown Directive", exact=False).count(),
            "failed": box.locator(".jp-MarkdownCell [data-mime-type='application/vnd.jupyter.stderr']").count(),
            "shown": box.locator(".jp-MarkdownCell details[open]").count(),
            "closed": box.locator(".jp-MarkdownCell details:not([open])").count()}


def _assert_reads(name: str, when: str, seen: dict, prose: str) -> None:
    texts = seen["texts"]
    raw = [(t[:80], token_) for t in texts for token_ in RAW_MYST if token_ in t]
    assert not raw, f"{name} {when}: raw MyST in rendered markdown: {raw[:5]}"
    bare = sorted({m for t in texts for m in re.findall(r"\bfig-[\w-]+", t)})
    assert not bare, f"{name} {when}: figure references shown as their label: {bare[:5]}"
    unevaluated = [t[:120] for t in texts if "claims.glued." in t]
    assert not unevaluated, f"{name} {when}: numbers shown as their expression: {unevaluated[:3]}"
    assert not seen["failed"], f"{name} {when}: {seen['failed']} expressions of the prose failed in the kernel"
    assert not seen["missing"], f"{name} {when}: values or figure numbers not shown: {seen['missing'][:5]}"
    n_solutions = prose.count("{solution}")
    assert seen["shown"] == 0 and seen["closed"] >= n_solutions, (
        f"{name} {when}: {seen['shown']} solutions open, {seen['closed']} closed of {n_solutions}")


def _move_first_control(page, cell) -> str | None:
    """Move the explorer's first control one step with the keyboard (a slider's handle: right arrow,
    left at the end of its range; a dropdown: its next option) and wait for a new figure; None when
    it came, else what went wrong."""
    img = cell.locator(".jp-OutputArea-output img").first
    try:
        img.wait_for(timeout=RUN_TIMEOUT_MS)
    except Exception:
        return "no figure"
    before = img.get_attribute("src") or ""
    if not _is_figure(before):
        return f"no figure (img src {before[:40]!r})"
    if page.locator(".jp-Dialog").count():
        return f"a dialog is in the way: {page.locator('.jp-Dialog').first.inner_text()[:200]!r}"
    control = cell.locator(".widget-slider .noUi-handle, .widget-dropdown select").first
    control.scroll_into_view_if_needed()
    if control.evaluate("e => e.tagName") == "SELECT":
        options = control.locator("option").all_inner_texts()
        now = control.evaluate("e => e.selectedIndex")
        control.select_option(index=(now + 1) % len(options))
        what = f"dropdown {options[now]!r} -> {options[(now + 1) % len(options)]!r}"
    else:
        readout = control.locator("xpath=ancestor::*[contains(@class, 'widget-slider')][1]").locator(".widget-readout")
        old = readout.inner_text()
        control.focus()
        page.keyboard.press("ArrowRight")
        try:   # the readout follows the key at once, or within seconds on a loaded machine
            page.wait_for_function("([r, old]) => r.innerText !== old", arg=[readout.element_handle(), old], timeout=5000)
        except Exception:   # at the end of its range
            page.keyboard.press("ArrowLeft")
        what = f"slider {old} -> {readout.inner_text()}"
    try:
        page.wait_for_function("([c, old]) => { const img = c.querySelector('.jp-OutputArea-output img');"
                               " return img && img.src !== old && img.offsetParent !== null; }",
                               arg=[cell.element_handle(), before], timeout=REDRAW_TIMEOUT_MS)
    except Exception:
        return f"{what}: the figure did not change ({cell.inner_text()[-300:]!r})"
    return None


def _infeasible_value_is_explained(page, panel: str) -> None:
    """Chapter 3, explorer of Fig 3.3: typing k3 = 0.5, which (3.6) forbids, shows the message, not a
    traceback; k2 typed as a student would changes the figure."""
    cell = page.locator(f"#{panel} .jp-Notebook .jp-Cell").nth(_explorer_index())
    before = _figure_src(cell)
    _readout(cell, "k2").click()
    page.keyboard.press("Control+A")
    page.keyboard.type("35")
    page.keyboard.press("Enter")
    page.wait_for_function("([c, old]) => { const img = c.querySelector('.jp-OutputArea-output img');"
                           " return img && img.src !== old; }", arg=[cell.element_handle(), before],
                           timeout=REDRAW_TIMEOUT_MS)
    cell.screenshot(path=str(SHOTS / "live_lab_slider.png"))
    _readout(cell, "k3").click()
    page.keyboard.press("Control+A")
    page.keyboard.type("0.5")
    page.keyboard.press("Enter")
    message = cell.get_by_text("must be >= 1", exact=False).first
    message.wait_for(timeout=REDRAW_TIMEOUT_MS)
    text = message.inner_text()
    assert "k3 = 0.5" in text and "(3.6)" in text, text
    assert cell.locator("[data-mime-type='application/vnd.jupyter.error']").count() == 0, "a traceback is shown"
    cell.screenshot(path=str(SHOTS / "live_lab_error.png"))
