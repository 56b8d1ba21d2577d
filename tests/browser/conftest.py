"""Fixtures of the browser suite (``site_checks.py``): a local server, Chromium, loaded pages.

The suite is not collected by ``pytest tests`` (its file name does not start with
``test_``); ``scripts/test.sh`` runs it explicitly after the book build, with the network
off. Environment: ``PP_SITE`` (built HTML, default ``_build/html``), ``PP_TOC`` (default
``_toc.yml``), ``PP_SHOTS`` (screenshots, default ``_build/screenshots``).
"""
from __future__ import annotations

import functools
import http.server
import os
import shutil
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import pytest

ROOT = Path(__file__).resolve().parents[2]
SITE = Path(os.environ.get("PP_SITE", ROOT / "_build" / "html"))
SHOTS = Path(os.environ.get("PP_SHOTS", ROOT / "_build" / "screenshots"))
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]
#: jupyter-book 1 declares sphinx-thebe's THEBE_JS_URL twice on every page: harmless, and not ours
KNOWN_ERRORS = {"Identifier 'THEBE_JS_URL' has already been declared"}
#: The longest any page action may wait (loading, MathJax, a screenshot, a click), for every page
#: the ``browser`` fixture opens; Playwright's default is 30 s. Not a speed check: on 2 loaded cores
#: (the browser suite beside the unit tests) CI once needed more than 20 s to start MathJax on
#: chapter 3 and more than 30 s for the full-page screenshot of chapter 4.
WAIT_MS = 120_000
#: How often a page's wait condition is evaluated (ms). Playwright's default evaluates it on every
#: animation frame, which keeps the renderer drawing 60 frames a second for as long as the suite
#: waits (a JupyterLab *Run All* lasts minutes, the notebook's whole DOM laid out on each frame).
POLL_MS = 100
#: the window of the site checks' pages
VIEWPORT = {"width": 1200, "height": 900}


def _typeset(page) -> None:
    """Wait until MathJax has typeset ``page`` (at once when it has no math).

    When MathJax does not start, the error says what the page had loaded of it, so that a slow
    machine and a missing script can be told apart.
    """
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    if not page.locator(".math").count():
        return
    try:
        page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise")
    except PlaywrightTimeout:
        seen = page.evaluate("""() => ({state: document.readyState,
            mathjax: performance.getEntriesByType('resource').filter(e => e.name.includes('mathjax'))
                     .map(e => [e.name, Math.round(e.responseEnd), e.transferSize])})""")
        raise AssertionError(f"MathJax did not start within {WAIT_MS // 1000} s on {page.url}: "
                             f"document {seen['state']}, MathJax resources (url, ms, bytes) {seen['mathjax']}") from None
    page.evaluate("MathJax.startup.promise")


@pytest.fixture(scope="session")
def typeset():
    """``typeset(page)``: wait until MathJax has typeset the page (see ``_typeset``)."""
    return _typeset


@dataclass
class Loaded:
    """A page loaded once per session, with what happened while it loaded."""

    name: str
    page: object                   # playwright Page, left open for the interactive checks
    errors: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    foreign: list[str] = field(default_factory=list)
    nbytes: int = 0
    open_nbytes: int = 0           # what the page transferred when it opened (before any scrolling)
    responses: list = field(default_factory=list)   # (url, bytes) of every response, in order
    open_responses: int = 0        # how many of them came before the page had opened
    shot: Path | None = None
    changed: bool = False          # its scheme or width changed by a reader check (site_checks.reader)


@pytest.fixture(scope="session")
def base_url() -> Iterator[str]:
    """``SITE`` served on 127.0.0.1 (an ephemeral port) for the whole session."""
    if not (SITE / "index.html").is_file():
        pytest.exit(f"browser suite: no built site at {SITE} (run `make book` first)", returncode=2)

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args) -> None:
            pass

    class Server(http.server.ThreadingHTTPServer):
        request_queue_size = 128   # four browsers opening pages at once (the default backlog is 5)

    server = Server(("127.0.0.1", 0), functools.partial(Quiet, directory=str(SITE)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_port}/"
    server.shutdown()


def _polled(page):
    """``page`` with its ``wait_for_function`` polling every ``POLL_MS`` unless told otherwise."""
    wait = page.wait_for_function
    page.wait_for_function = lambda expression, *, polling=POLL_MS, **kw: wait(expression, polling=polling, **kw)
    return page


class _Patient:
    """A Playwright browser whose pages and contexts wait up to ``WAIT_MS`` for any action, and
    evaluate a wait condition every ``POLL_MS``."""

    def __init__(self, browser) -> None:
        self._browser = browser

    def new_page(self, **kw):
        page = self._browser.new_page(**kw)
        page.set_default_timeout(WAIT_MS)
        return _polled(page)

    def new_context(self, **kw):
        ctx = self._browser.new_context(**kw)
        ctx.set_default_timeout(WAIT_MS)
        new_page = ctx.new_page
        ctx.new_page = lambda **kw: _polled(new_page(**kw))
        return ctx

    def __getattr__(self, name: str):
        return getattr(self._browser, name)


@pytest.fixture(scope="session")
def browser():
    """Debian's chromium driven by Playwright (never a downloaded browser); see ``_Patient``."""
    from playwright.sync_api import sync_playwright

    exe = shutil.which("chromium")
    if exe is None:
        pytest.exit("browser suite: `chromium` not found; install Debian's package: apt-get install chromium",
                    returncode=2)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=FLAGS)
        yield _Patient(b)
        b.close()


@pytest.fixture(scope="session")
def pages(base_url: str, browser) -> Iterator[dict]:
    """``load(name)``: the page ``name`` loaded (once), math typeset, screenshot saved."""
    cache: dict[str, Loaded] = {}

    def load(name: str) -> Loaded:
        if name in cache:
            got = cache[name]
            if got.changed:   # back to light and its width for the next check
                got.page.emulate_media(color_scheme="light")
                got.page.wait_for_function("document.documentElement.dataset.theme === 'light'")
                got.page.set_viewport_size(VIEWPORT)
                got.changed = False
            return got
        page = browser.new_page(viewport=VIEWPORT)
        got = Loaded(name, page)
        page.on("pageerror", lambda e: str(e.message) in KNOWN_ERRORS or got.errors.append(f"js: {e.message}"))
        page.on("console", lambda m: m.type == "error" and got.errors.append(f"console: {m.text}"))
        page.on("requestfailed", lambda r: got.failed.append(f"{r.url} ({r.failure})"))

        def response(r) -> None:
            if r.status >= 400:
                got.failed.append(f"{r.url} (HTTP {r.status})")
            n = int(r.headers.get("content-length", 0) or 0)
            got.nbytes += n
            got.responses.append((r.url, n))

        page.on("response", response)
        page.on("request", lambda r: r.url.startswith((base_url, "data:", "blob:")) or got.foreign.append(r.url))
        page.goto(base_url + name + ".html", wait_until="networkidle")
        try:
            _typeset(page)
        except AssertionError as e:
            raise AssertionError(f"{e}; failed requests {got.failed}; errors {got.errors}") from None
        got.open_nbytes = got.nbytes
        got.open_responses = len(got.responses)
        SHOTS.mkdir(parents=True, exist_ok=True)
        got.shot = SHOTS / (name.replace("/", "_") + ".jpg")   # JPEG: a third less work than PNG for a tall page
        page.screenshot(path=str(got.shot), full_page=True, quality=85)
        cache[name] = got
        return got

    yield load
    for got in cache.values():
        got.page.close()


def pytest_collection_modifyitems(items) -> None:
    """The reader checks last, those of each page one after the other, in page order: they change the
    scheme and width of the page the other checks loaded (``site_checks.reader``), so each page is
    reset once at most. Every other test keeps its order."""
    readers = [item for item in items if "reader" in getattr(item, "fixturenames", ())]
    if not readers:
        return
    order = {name: k for k, name in enumerate(dict.fromkeys(item.callspec.params["name"] for item in readers))}
    rest = [item for item in items if "reader" not in getattr(item, "fixturenames", ())]
    items[:] = rest + sorted(readers, key=lambda item: order[item.callspec.params["name"]])


# ----------------------------------------------------------------------------- summary line for CI

_counts = {"passed": 0, "failed": 0, "pending": []}


def pytest_runtest_logreport(report) -> None:
    if "site_checks" not in report.nodeid and "live_lab" not in report.nodeid:
        return
    if report.when == "call" or report.outcome != "passed":
        if hasattr(report, "wasxfail") and report.skipped:
            _counts["passed"] += 1
            _counts["pending"].append(report.nodeid.split("::")[-1])
        elif report.passed and report.when == "call":
            _counts["passed"] += 1
        elif report.failed:
            _counts["failed"] += 1


def pytest_unconfigure(config) -> None:
    if _counts["passed"] or _counts["failed"]:
        if _counts["pending"]:
            print(f"browser: pending (expected to fail until the chapter lands): {' '.join(_counts['pending'])}")
        print(f"browser: {_counts['passed']} passed, {_counts['failed']} failed")
