"""The live path of a reader: JupyterLab on localhost, a chapter run in a real kernel, a slider moved.

Run by ``scripts/browser.sh`` (so by ``make test``) with the network off, like the site checks::

    unshare -n sh -c 'ip link set lo up && .venv/bin/pytest tests/browser/live_lab.py'

What it does, as a student would after ``make lab``: start JupyterLab (token, no browser,
127.0.0.1, copies of the book's notebooks in a temporary folder so the checkout is never
written), open them in Debian's chromium and

* open every notebook without running it: the prose is rendered MyST with its computed numbers
  (saved in the markdown cells with the outputs), the exercises' solutions are collapsed;
* save chapter 3 unchanged: the same bytes (``git status`` stays clean after a session);
* run chapter 3 up to the explorer of Fig 3.3 (law (3.5)), move its ``k2`` slider and see the
  figure change, then set ``k3 = 0.5``, which (3.6) forbids, and see the error message;
* *Run All* on chapter 3: the kernel re-evaluates every number of the prose, none shows raw.

*Run All* only on chapter 3 (the largest: 11 explorers, 79 quoted numbers): on every chapter it
would add about 15 min on a 2-core machine. Cost here: ~3-9 min (kernel start, the chapter's
cells, redraws), depending on the machine's load. Every explorer of every chapter is moved in
a real kernel by ``tests/test_widgets.py`` instead.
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


def test_open_and_save_changes_no_byte(lab, browser):
    """Opening the chapter (its kernel starts) and saving it unchanged rewrites the same bytes:
    ``git status`` stays clean after a JupyterLab session."""
    url, token, book = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.goto(f"{url}/lab/tree/{NOTEBOOK.name}?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("(() => { const k = window.jupyterapp && jupyterapp.shell.currentWidget &&"
                           " jupyterapp.shell.currentWidget.sessionContext.session?.kernel;"
                           " return k && k.status === 'idle'; })()", timeout=RUN_TIMEOUT_MS)
    page.evaluate("async () => { await jupyterapp.commands.execute('docmanager:save'); }")
    page.wait_for_timeout(2000)
    saved = (book / NOTEBOOK.name).read_bytes()
    page.close()
    assert saved == NOTEBOOK.read_bytes(), "JupyterLab rewrote the notebook on save"


def test_live_explorer_in_jupyterlab(lab, browser):
    url, token, _ = lab
    index = _explorer_index()
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    foreign: list[str] = []
    page.on("request", lambda r: r.url.startswith((url, "data:", "blob:", "ws://127.0.0.1")) or foreign.append(r.url))
    page.goto(f"{url}/lab/tree/{NOTEBOOK.name}?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("window.jupyterapp && jupyterapp.shell.currentWidget && "
                           "jupyterapp.shell.currentWidget.content && "
                           "jupyterapp.shell.currentWidget.content.widgets.length > 0", timeout=RUN_TIMEOUT_MS)
    # wait for the kernel, then run every cell above the explorer and the explorer itself
    page.wait_for_function("(() => { const k = jupyterapp.shell.currentWidget.sessionContext.session?.kernel;"
                           " return k && k.status === 'idle'; })()", timeout=RUN_TIMEOUT_MS)
    page.evaluate(f"""async () => {{
        const panel = jupyterapp.shell.currentWidget;
        panel.content.activeCellIndex = {index};
        await jupyterapp.commands.execute('notebook:run-all-above');
        panel.content.activeCellIndex = {index};
        await jupyterapp.commands.execute('notebook:run-cell');
    }}""")
    cell = page.locator(".jp-Notebook .jp-Cell").nth(index)
    cell.locator(".jp-OutputArea-output img").first.wait_for(timeout=RUN_TIMEOUT_MS)
    shots = Path(os.environ.get("PP_SHOTS", ROOT / "_build" / "screenshots"))
    shots.mkdir(parents=True, exist_ok=True)
    cell.scroll_into_view_if_needed()
    errors_above = page.locator(".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.stderr'], "
                                ".jp-RenderedText[data-mime-type='application/vnd.jupyter.error']")
    assert errors_above.count() == 0, f"a cell failed: {errors_above.first.inner_text()[:500]}"
    before = _figure_src(cell)
    assert _is_figure(before), f"the explorer shows no figure (img src {before[:40]!r})"

    # move one slider: the figure is redrawn by the kernel
    k2 = _readout(cell, "k2")
    k2.click()
    page.keyboard.press("Control+A")
    page.keyboard.type("35")
    page.keyboard.press("Enter")
    page.wait_for_function(
        "([i, old]) => { const c = document.querySelectorAll('.jp-Notebook .jp-Cell')[i];"
        " const img = c && c.querySelector('.jp-OutputArea-output img');"
        " return img && img.src && img.src !== old; }", arg=[index, before], timeout=REDRAW_TIMEOUT_MS)
    after = _figure_src(cell)
    assert after != before and _is_figure(after)
    cell.screenshot(path=str(shots / "live_lab_slider.png"))

    # an infeasible value: (3.6) needs k3 >= 1; the explorer shows the message, not a traceback
    k3 = _readout(cell, "k3")
    k3.click()
    page.keyboard.press("Control+A")
    page.keyboard.type("0.5")
    page.keyboard.press("Enter")
    message = cell.get_by_text("must be >= 1", exact=False).first
    message.wait_for(timeout=REDRAW_TIMEOUT_MS)
    text = message.inner_text()
    assert "k3 = 0.5" in text and "(3.6)" in text, text
    assert cell.locator("[data-mime-type='application/vnd.jupyter.error']").count() == 0, "a traceback is shown"
    cell.screenshot(path=str(shots / "live_lab_error.png"))
    assert not foreign, f"requests left 127.0.0.1: {foreign[:5]}"
    page.close()


#: MyST that must never show as text in a rendered markdown cell
RAW_MYST = ("{glue", "{eval}", ":::{", "```{", ":label:", ":class:", "{numref}", "{cite}", "{ref}")


def test_run_all_reads_as_on_the_site(lab, browser):
    """Run All on the chapter: the markdown is rendered MyST (jupyterlab-myst), every computed
    number of the prose (``{eval}`claims.glued.NAME` ``) shows its value, the solutions of the
    exercises are collapsed."""
    url, token, _ = lab
    cells = json.loads(NOTEBOOK.read_text())["cells"]
    names = sorted({m for c in cells if c["cell_type"] == "markdown"
                    for m in re.findall(r"\{eval\}`claims\.glued\.(\w+)`", "".join(c["source"]))})
    assert names, "the chapter quotes no computed number"
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.goto(f"{url}/lab/tree/{NOTEBOOK.name}?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("(() => { const k = window.jupyterapp && jupyterapp.shell.currentWidget &&"
                           " jupyterapp.shell.currentWidget.sessionContext.session?.kernel;"
                           " return k && k.status === 'idle'; })()", timeout=RUN_TIMEOUT_MS)
    page.evaluate("async () => { await jupyterapp.commands.execute('notebook:run-all-cells'); }")
    page.wait_for_function("(() => { const p = jupyterapp.shell.currentWidget;"
                           " return p.sessionContext.session.kernel.status === 'idle' &&"
                           " !document.querySelector('.jp-InputPrompt')?.textContent.includes('*') &&"
                           " [...document.querySelectorAll('.jp-InputPrompt')].every(e => !e.textContent.includes('*')); })()",
                           timeout=4 * RUN_TIMEOUT_MS)
    page.wait_for_timeout(3000)   # the last markdown cells' expressions come back from the kernel
    rendered = page.locator(".jp-MarkdownCell .jp-RenderedMarkdown, .jp-MarkdownCell .myst")
    texts = rendered.all_inner_texts()
    assert texts, "no rendered markdown cell"
    raw = [(t[:80], token_) for t in texts for token_ in RAW_MYST if token_ in t]
    assert not raw, f"raw MyST in rendered markdown: {raw[:5]}"
    unknown = page.get_by_text("Unknown Directive", exact=False)
    assert unknown.count() == 0, "a directive jupyterlab-myst does not know"
    unevaluated = [t for t in texts if "claims.glued." in t]
    assert not unevaluated, f"numbers not evaluated: {[t[:120] for t in unevaluated[:3]]}"
    errors = page.locator(".jp-Notebook [data-mime-type='application/vnd.jupyter.error']")
    assert errors.count() == 0, errors.first.inner_text()[:500]
    # solutions collapsed: their text is in the page but not visible until opened
    solution = page.get_by_text("The surprise is the time to the goal", exact=False).first
    assert solution.count() == 1 and not solution.is_visible(), "a solution is in plain view"
    shots = Path(os.environ.get("PP_SHOTS", ROOT / "_build" / "screenshots"))
    shots.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(shots / "live_lab_run_all.png"))
    page.close()


CHAPTERS = sorted(p.name for p in NOTEBOOK.parent.glob("*.ipynb"))


@pytest.fixture(scope="module")
def lab_page(lab, browser):
    """One JupyterLab page for the notebooks opened one after the other (the app loads once)."""
    url, token, _ = lab
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.goto(f"{url}/lab?token={token}", wait_until="domcontentloaded")
    page.wait_for_function("window.jupyterapp && jupyterapp.started !== undefined", timeout=RUN_TIMEOUT_MS)
    page.evaluate("async () => { await jupyterapp.started; await jupyterapp.restored; jupyterapp.shell.closeAll(); }")
    yield page
    page.close()


@pytest.mark.parametrize("name", CHAPTERS)
def test_every_notebook_reads_on_open(lab_page, name):
    """Each notebook as a student first sees it in JupyterLab, before running anything: the markdown
    is rendered MyST, every computed number of the prose shows its value (kept in the cell's
    metadata with the saved outputs, :func:`pputils.claims.inline.expression_results`), and the
    solutions of the exercises are collapsed."""
    page = lab_page
    cells = json.loads((NOTEBOOK.parent / name).read_text())["cells"]
    prose = "".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    n_md = sum(c["cell_type"] == "markdown" for c in cells)
    panel = page.evaluate("async (path) => { const w = await jupyterapp.commands.execute('docmanager:open',"
                          " {path, kernel: {name: 'python3'}}); await w.context.ready; window.ppOpened = w;"
                          " return w.id; }", name)   # kept: a page without focus has no currentWidget
    md = f"#{panel} .jp-MarkdownCell .myst"   # this notebook's cells only
    page.wait_for_function(f"(() => {{ const m = [...document.querySelectorAll('{md}')];"
                           f" return m.length >= {n_md} && m.every(e => e.innerText.trim().length > 0); }})()",
                           timeout=RUN_TIMEOUT_MS)
    values = [e["result"]["data"]["text/plain"] for c in cells for e in c["metadata"].get("user_expressions", [])]
    deadline = time.monotonic() + 60
    while True:   # the expressions' values are rendered after the markdown, one by one
        texts = page.locator(md).all_inner_texts()
        missing = [v for v in values if v not in "\n".join(texts)]
        if not missing or time.monotonic() > deadline:
            break
        page.wait_for_timeout(250)
    page.screenshot(path=str(Path(os.environ.get("PP_SHOTS", ROOT / "_build" / "screenshots")) / f"lab_open_{Path(name).stem}.png"))
    raw = [(t[:80], token_) for t in texts for token_ in RAW_MYST if token_ in t]
    unknown = page.locator(f"#{panel}").get_by_text("Unknown Directive", exact=False).count()
    unevaluated = [t[:120] for t in texts if "claims.glued." in t]
    shown = page.locator(f"#{panel} .jp-MarkdownCell details[open]").count()
    closed = page.locator(f"#{panel} .jp-MarkdownCell details:not([open])").count()
    page.evaluate("async () => { const w = window.ppOpened; await w.sessionContext.shutdown(); w.dispose(); }")
    assert not raw, f"{name}: raw MyST in rendered markdown: {raw[:5]}"
    # the API page's reference is written by Sphinx's autodoc (eval-rst blocks), which only the site
    # renders: JupyterLab shows each block as an unknown directive with its content; help() in a cell
    # shows the same docstrings. Any other unknown directive fails.
    assert unknown == prose.count("```{eval-rst}"), f"{name}: {unknown} directives jupyterlab-myst does not know"
    assert not unevaluated, f"{name}: numbers shown as their expression: {unevaluated[:3]}"
    assert len(values) == prose.count("{eval}`"), f"{name}: an expression without its saved value"
    assert not missing, f"{name}: values not shown: {missing[:5]}"
    n_solutions = prose.count("{solution}")
    assert shown == 0 and closed >= n_solutions, f"{name}: {shown} solutions open, {closed} closed of {n_solutions}"
