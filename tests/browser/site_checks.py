"""The built site in headless Chromium, served on 127.0.0.1 (run with the network off).

Run by ``scripts/test.sh`` after the book build::

    unshare -n sh -c 'ip link set lo up && .venv/bin/pytest tests/browser/site_checks.py'

Every page of ``_toc.yml``: loads without console errors, failed or foreign requests;
its math is typeset; it shows no dead ipywidget; it stays under ``MAX_PAGE_BYTES``; a
full-page screenshot is saved. Chapters: every thesis figure number is a figure caption,
every simulated figure has a kernel-free explorer whose sliders change the frame without
resetting each other, whose frames are files fetched on demand at twice the CSS pixel
density, and the chapter-5 turtle animation plays. A page transfers at most 4 MB when it opens.
Readers (issue 25): axe-core finds no serious or critical violation on any page, light or dark;
at 390 and 1280 px nothing is cut and there is one search control; an explorer and the animation
work from the keyboard alone.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

TOC = Path(os.environ.get("PP_TOC", Path(__file__).resolve().parents[2] / "_toc.yml"))

#: one process for every check of the built site (scripts/browser.sh: pytest-xdist --dist loadgroup)
pytestmark = pytest.mark.xdist_group("site")

#: Thesis figures per chapter page (the single list of what the site must show).
FIGURE_COUNTS = {"book/ch2_preliminaries": 3, "book/ch3_polar": 12, "book/ch4_time_varying": 16, "book/ch5_ros": 6}
FIGURES = {page: [f"{page.split('/ch')[1][0]}.{m}" for m in range(1, n + 1)] for page, n in FIGURE_COUNTS.items()}
#: Drawn, not simulated: no explorer expected.
DIAGRAMS = {"2.1", "2.2", "3.1", "5.1", "5.2"}
#: The page with the turtle animation (matplotlib ``to_jshtml``).
ANIMATION_PAGE = "book/ch5_ros"
#: Chapter checks ("figures", "explorers", "animation") that cannot pass yet, by page.
#: They are strict xfails: they must fail now, and they fail the suite once they pass,
#: until removed from here. Empty it as the chapters land; it must be empty at release.
PENDING: dict[str, set[str]] = {}
#: Largest total a page may download when it opens (HTML, images, scripts, fonts; issue 12).
MAX_PAGE_BYTES = 4_000_000
#: Largest total after a full-page screenshot has loaded every lazy image too.
MAX_PAGE_BYTES_SCROLLED = 10_000_000


def toc_pages(toc: Path = TOC) -> list[str]:
    """Every file of the table of contents, in order (``book/ch3_polar``)."""
    import yaml

    data = yaml.safe_load(toc.read_text())
    pages: list[str] = []

    def walk(node) -> None:
        if isinstance(node, dict):
            if "file" in node:
                pages.append(str(node["file"]).removesuffix(".md").removesuffix(".ipynb"))
            for key in ("parts", "chapters", "sections"):
                for child in node.get(key, []):
                    walk(child)
        elif isinstance(node, list):
            for child in node:
                walk(child)

    pages.append(str(data["root"]))
    walk({k: v for k, v in data.items() if k != "root"})
    return pages


PAGES = toc_pages()
#: TeX left in the rendered text (outside code) means MathJax did not typeset it.
RAW_TEX = re.compile(r"\\\(|\\\)|\\\[|\\\]|\$\$|\\(?:frac|begin|end|mathrm|left|right|dot|hat|bar|rho|gamma|"
                     r"delta|theta|omega|alpha|epsilon|varepsilon|sum|int|sqrt|cdot|le|ge)\b")


def chapter(page: str, check: str) -> object:
    """A chapter page as a parameter of ``check``, xfail (strict) while in PENDING."""
    pending = check in PENDING.get(page, ())
    marks = [pytest.mark.xfail(strict=True, reason=f"PENDING: {check} of {page}")] if pending else []
    return pytest.param(page, marks=marks, id=page)

_TEXT_JS = """() => {
  const body = document.querySelector("main") || document.body;
  const copy = body.cloneNode(true);
  copy.querySelectorAll("pre, code, script, style, mjx-container, mjx-assistive-mml, .highlight, textarea")
      .forEach(e => e.remove());
  return copy.textContent;
}"""


@pytest.mark.parametrize("name", PAGES)
def test_page_loads_cleanly(pages, name: str) -> None:
    got = pages(name)
    problems = got.errors + [f"failed request: {u}" for u in got.failed] + [f"foreign: {u}" for u in got.foreign]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("name", PAGES)
def test_math_typeset(pages, name: str) -> None:
    page = pages(name).page
    untypeset = page.evaluate("() => [...document.querySelectorAll('.math')]"
                              ".filter(e => !e.querySelector('mjx-container')).map(e => e.textContent.slice(0, 80))")
    assert not untypeset, f"math not typeset: {untypeset[:5]}"
    raw = sorted({m.group(0) for m in RAW_TEX.finditer(page.evaluate(_TEXT_JS))})
    assert not raw, f"raw TeX in the page text: {raw}"


@pytest.mark.parametrize("name", PAGES)
def test_no_dead_widgets(pages, name: str) -> None:
    page = pages(name).page
    counts = page.evaluate("""() => ({
      widgets: document.querySelectorAll('.jupyter-widgets, .widget-area').length,
      state: document.querySelectorAll('script[type="application/vnd.jupyter.widget-state+json"]').length,
      views: document.querySelectorAll('script[type="application/vnd.jupyter.widget-view+json"]').length})""")
    assert counts == {"widgets": 0, "state": 0, "views": 0}, f"ipywidgets on the static page: {counts}"


@pytest.mark.parametrize("name", PAGES)
def test_page_size(pages, name: str) -> None:
    got = pages(name)
    assert 0 < got.open_nbytes <= MAX_PAGE_BYTES, f"{name} downloads {got.open_nbytes / 1e6:.2f} MB when it opens"
    assert got.nbytes < MAX_PAGE_BYTES_SCROLLED, f"{name} downloads {got.nbytes / 1e6:.1f} MB scrolled through"


@pytest.mark.parametrize("name", PAGES)
def test_explorers_cost_nothing_at_open(pages, name: str) -> None:
    """Explorer frames are fetched when shown: while the page opens, at most the starting
    frame of an explorer near the viewport (the browser's lazy-loading distance), never
    another combination; an explorer's own HTML (sliders, script, frame list) stays small."""
    got = pages(name)
    frames = [u.split("/_explorer/")[1] for u, _ in got.responses[:got.open_responses] if "/_explorer/" in u]
    starts = got.page.evaluate("() => Object.fromEntries([...document.querySelectorAll('.pp-explorer')].map(e => "
                               "[e.dataset.folder, JSON.parse(e.querySelector('script.pp-explorer-data').textContent)"
                               ".defaults.join('-') + '.png']))")
    others = [f for f in frames if starts.get(f.split("/")[0]) != f.split("/")[1]]
    assert not others, f"frames of other combinations fetched at open: {others}"
    assert len(frames) == len(set(frames)) <= len(starts)
    sizes = got.page.evaluate("() => [...document.querySelectorAll('.pp-explorer')].map(e => e.outerHTML.length)")
    assert all(n < 40_000 for n in sizes), f"explorer HTML of {max(sizes)} bytes"


@pytest.mark.parametrize("name", PAGES)
def test_screenshot_saved(pages, name: str) -> None:
    shot = pages(name).shot
    assert shot is not None and shot.is_file() and shot.stat().st_size > 1000, shot


_STATE = ("e => [e.querySelector('img.pp-explorer-frame').getAttribute('src'), "
          "e.querySelector('.pp-explorer-error').textContent, e.querySelector('.pp-explorer-note-stop').textContent, "
          "e.querySelector('.pp-explorer-provenance').textContent]")


@pytest.mark.parametrize("name", PAGES)
def test_explorer_sliders_change_frame(pages, name: str) -> None:
    """Every slider of every explorer on the page: one key press shows another frame."""
    page = pages(name).page
    explorers = page.locator(".pp-explorer")
    for i in range(explorers.count()):
        ex = explorers.nth(i)
        sliders = ex.locator("input.pp-explorer-slider")
        for j in range(sliders.count()):
            slider = sliders.nth(j)
            before = ex.evaluate(_STATE)
            at_end = slider.evaluate("s => +s.value === +s.max")
            slider.scroll_into_view_if_needed()
            slider.press("ArrowLeft" if at_end else "ArrowRight")
            after = ex.evaluate(_STATE)
            label = f"explorer {ex.get_attribute('data-figure')} slider {slider.get_attribute('data-param')}"
            assert after != before, f"{label}: the frame did not change"


_SET_ALL = """(e, pick) => {
  const s = [...e.querySelectorAll('input.pp-explorer-slider')];
  s.forEach((x, i) => { x.value = pick === 'max' ? x.max : (i % 2 ? x.max : x.min);
                        x.dispatchEvent(new Event('input')); });
  return {values: s.map(x => x.value), key: e.dataset.key,
          src: e.querySelector('img.pp-explorer-frame').getAttribute('src'),
          hidden: e.querySelector('img.pp-explorer-frame').hidden,
          error: e.querySelector('.pp-explorer-error').textContent};
}"""


@pytest.mark.parametrize("name", PAGES)
def test_explorers_show_every_combination(pages, name: str) -> None:
    """Moving one slider never resets another, and every combination tried has its own frame
    (a file next to the page that loads) or its message: never a blank."""
    page = pages(name).page
    explorers = page.locator(".pp-explorer")
    for i in range(explorers.count()):
        ex = explorers.nth(i)
        label = f"explorer {ex.get_attribute('data-figure')}"
        seen: dict = {}
        for pick in ("max", "alternate"):
            got = ex.evaluate(_SET_ALL, pick)
            maxes = ex.evaluate("e => [...e.querySelectorAll('input.pp-explorer-slider')].map(x => x.max)")
            want = maxes if pick == "max" else [m if k % 2 else "0" for k, m in enumerate(maxes)]
            assert got["values"] == want, f"{label}: a slider was reset ({got['values']} != {want})"
            assert got["key"] == "-".join(want), f"{label}: shows {got['key']} for {want}"
            if got["hidden"]:
                assert got["error"].strip(), f"{label}: combination {got['key']} is blank"
            else:
                assert not got["src"].startswith("data:"), f"{label}: frames must be files, not inlined"
                ok = page.evaluate("u => fetch(u).then(r => r.ok && r.headers.get('content-type') === 'image/png')",
                                   got["src"])
                assert ok, f"{label}: frame {got['src']} does not load"
                seen[got["key"]] = got["src"]
        assert len(set(seen.values())) == len(seen), f"{label}: two combinations show one frame: {seen}"


@pytest.mark.parametrize("name", [p for p in FIGURES])
def test_explorer_frames_are_crisp(pages, name: str) -> None:
    """The first explorer's frame has at least twice as many pixels as it is wide on the page."""
    page = pages(name).page
    ex = page.locator(".pp-explorer").first
    if not ex.count():
        return
    img = ex.locator("img.pp-explorer-frame")
    img.scroll_into_view_if_needed()
    page.wait_for_function("i => i.complete && i.naturalWidth > 0", arg=img.element_handle())
    natural, shown = img.evaluate("i => [i.naturalWidth, i.getBoundingClientRect().width]")
    assert natural >= 1.9 * shown, f"frame {natural} px wide shown at {shown:.0f} CSS px"


@pytest.mark.parametrize("name", [chapter(p, "figures") for p in FIGURES])
def test_figure_numbers(pages, name: str) -> None:
    page = pages(name).page
    captions = page.evaluate("() => [...document.querySelectorAll('figcaption .caption-number, "
                             ".caption .caption-number')].map(e => e.textContent.trim())")
    found = {m.group(1) for c in captions if (m := re.fullmatch(r"Figure (\d+\.\d+)\.?", c))}
    expected = set(FIGURES[name])
    assert found == expected, f"missing {sorted(expected - found)}, unexpected {sorted(found - expected)}"


@pytest.mark.parametrize("name", [chapter(p, "explorers") for p in FIGURES])
def test_simulated_figures_have_explorers(pages, name: str) -> None:
    page = pages(name).page
    have = set(page.evaluate("() => [...document.querySelectorAll('.pp-explorer')].map(e => e.dataset.figure)"))
    wanted = {n for n in FIGURES[name] if n not in DIAGRAMS}
    assert wanted <= have, f"simulated figures without an explorer: {sorted(wanted - have)}"
    if name == "book/ch3_polar":   # frames are files next to the page, fetched when shown
        src = page.locator(".pp-explorer img.pp-explorer-frame").first.get_attribute("src")
        assert src and src.startswith("../_explorer/ppx-") and src.endswith(".png"), src


@pytest.mark.parametrize("name", [chapter(ANIMATION_PAGE, "animation")])
def test_turtle_animation_plays(pages, name: str) -> None:
    page = pages(name).page
    anim = page.locator(".animation").first
    assert anim.count() == 1, "no matplotlib animation on the page"
    img = anim.locator("img").first
    anim.scroll_into_view_if_needed()
    anim.locator("button[title='First frame']").click()
    first = img.get_attribute("src")
    anim.locator("button[title='Play']").click()
    _advances(page, img, first, "the animation did not advance after Play")
    anim.locator("button[title='Pause']").click()


def _advances(page, img, first: str, message: str) -> None:
    """Wait (up to conftest.WAIT_MS: a loaded machine delays the player's timer) until ``img`` shows
    another frame than ``first``."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function("([i, f]) => i.getAttribute('src') !== f", arg=[img.element_handle(), first])
    except PlaywrightTimeout:
        raise AssertionError(f"{message} within the suite's longest wait (conftest.WAIT_MS)") from None


#: Hosts the launch buttons point at; with no repository set in _config.yml no page may link them.
LAUNCH_HOSTS = ("mybinder.org", "colab.research.google.com", "github.com/pp-unicycle")


def _repository_url() -> str:
    import yaml

    data = yaml.safe_load(TOC.with_name("_config.yml").read_text()) or {}
    return str((data.get("repository") or {}).get("url") or "").strip()


@pytest.mark.parametrize("name", PAGES)
def test_no_dead_links(pages, name: str) -> None:
    """No launch button or install URL without a repository in _config.yml; every link inside
    the site points at a file that exists."""
    from urllib.parse import unquote, urlsplit

    site = Path(os.environ.get("PP_SITE", TOC.parent / "_build" / "html"))
    page = pages(name).page
    hrefs = page.evaluate("() => [...document.querySelectorAll('a[href]')].map(a => a.href)")
    base = page.url.split("#")[0]
    if not _repository_url():
        assert page.locator(".dropdown-launch-buttons, [data-bs-title*='Binder'], [title*='Colab']").count() == 0, \
            "launch buttons shown without repository.url in _config.yml"
        text = page.content()
        bad = sorted({h for h in LAUNCH_HOSTS if h in text})
        assert not bad, f"{name} mentions {bad} although _config.yml names no repository"
    missing = []
    root = urlsplit(base)
    for href in hrefs:
        parts = urlsplit(href)
        if parts.scheme not in ("http", "https") or parts.netloc != root.netloc:
            continue
        target = site / unquote(parts.path).lstrip("/")
        if parts.path.endswith("/"):
            target = target / "index.html"
        if not target.exists():
            missing.append(href)
    assert not missing, f"links to missing files: {sorted(set(missing))[:10]}"


# ----------------------------------------------------------------------------- dark mode, PDF link (issue 15)

#: A chapter with figures, explorers and math, to look at in dark mode.
DARK_PAGE = "book/ch3_polar"


def _luminance(css_color: str) -> float:
    """Relative brightness 0..1 of an ``rgb(...)``/``rgba(...)`` colour (transparent counts as 0)."""
    nums = [float(x) for x in re.findall(r"[\d.]+", css_color)]
    if len(nums) == 4 and nums[3] == 0 or len(nums) < 3:
        return 0.0
    r, g, b = nums[:3]
    return (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255


def test_dark_mode(base_url: str, browser) -> None:
    """The reader's system is dark: the theme (mode "auto") turns dark without a console error,
    figures, explorer frames and explorers keep a light, unfiltered backdrop, and the header
    button cycles the modes without errors."""
    ctx = browser.new_context(color_scheme="dark", viewport={"width": 1200, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("console", lambda m: m.type == "error" and errors.append(f"console: {m.text}"))
    page.on("pageerror", lambda e: "THEBE_JS_URL" in str(e.message) or errors.append(f"js: {e.message}"))
    try:
        page.goto(base_url + DARK_PAGE + ".html", wait_until="networkidle")
        # the theme's script resolves "auto" to the system's scheme once the page has loaded
        page.wait_for_function("document.documentElement.dataset.theme !== 'auto'")
        html = page.evaluate("() => ({mode: document.documentElement.dataset.mode, "
                             "theme: document.documentElement.dataset.theme, "
                             "bg: getComputedStyle(document.body).backgroundColor})")
        assert html["mode"] == "auto" and html["theme"] == "dark", html
        assert _luminance(html["bg"]) < 0.3, f"page background not dark: {html['bg']}"
        looks = page.evaluate("""() => [...document.querySelectorAll(
              '.bd-content figure img, .bd-content .cell_output img, .bd-content .pp-explorer')]
            .map(e => ({what: e.className || e.tagName, bg: getComputedStyle(e).backgroundColor,
                        filter: getComputedStyle(e).filter}))""")
        assert len(looks) >= 12, f"only {len(looks)} figures found on {DARK_PAGE}"
        dark = [x for x in looks if _luminance(x["bg"]) < 0.9 or x["filter"] not in ("none", "")]
        assert not dark, f"{len(dark)} of {len(looks)} figures without a light backdrop: {dark[:3]}"
        page.locator(".bd-content figure img").first.scroll_into_view_if_needed()
        page.screenshot(path=str(Path(os.environ.get("PP_SHOTS", TOC.parent / "_build" / "screenshots"))
                                  / "dark_mode.png"))
        seen = []
        button = page.locator(".theme-switch-button").first
        for _ in range(3):
            button.click()
            seen.append(page.evaluate("document.documentElement.dataset.mode + '/' + "
                                      "document.documentElement.dataset.theme"))
        assert sorted(seen) == ["auto/dark", "dark/dark", "light/light"], seen
        assert not errors, "\n".join(errors)
    finally:
        ctx.close()


def test_front_page_links_the_pdf(pages, base_url: str) -> None:
    """The front page links the book's PDF once `make pdf` has run, and the link works; before,
    the name is there without a link (pputils.interactive.explorer.link_pdf)."""
    page = pages(PAGES[0]).page
    links = page.locator("a[href$='pp-unicycle.pdf']")
    if not (TOC.parent / "_build" / "html" / "pp-unicycle.pdf").is_file():
        assert links.count() == 0 and page.locator("a.pp-pdf-missing").count() == 1
        pytest.skip("no PDF built (make pdf): no link to it")
    assert links.count() == 1, "no link to pp-unicycle.pdf on the front page"
    href = links.first.evaluate("a => a.href")
    got = page.request.get(href)
    assert got.status == 200 and got.body()[:5] == b"%PDF-", f"{href}: HTTP {got.status}"


# ----------------------------------------------------------------------------- readers (issue 25)

#: axe-core, fetched from npm by scripts/vendor-assets.sh (`make assets`) and injected into each page
AXE = TOC.parent / ".cache" / "axe-core" / "axe.min.js"
#: impacts that fail the scan (axe's "minor" and "moderate" findings are not gated)
SEVERE = ("serious", "critical")
#: axe's default rules (WCAG 2.x A/AA and best practices) plus this experimental one, which names
#: controls whose accessible name does not contain their visible text
AXE_OPTIONS = {"resultTypes": ["violations"], "rules": {"label-content-name-mismatch": {"enabled": True}}}
#: the width of the reader checks' page; the checks at phone width narrow that page's viewport
READER_WIDTH = 1280


@pytest.fixture
def reader(pages):
    """``reader(name, scheme, width)``: the page ``name`` as a reader with that colour scheme and window width
    sees it: the page the site checks loaded (:func:`conftest.pages`), after them (the reader checks come
    last, page by page: :func:`conftest.pytest_collection_modifyitems`), its scheme and width changed as
    when a reader's system turns dark or a window narrows: the theme follows the system's scheme ("auto"
    mode) and the layout the window. Loading it anew would typeset its math again."""
    def get(name: str, scheme: str = "light", width: int = READER_WIDTH):
        got = pages(name)
        got.changed = True   # the next load(name) puts it back to light and its own width
        page = got.page
        page.emulate_media(color_scheme=scheme)
        page.wait_for_function("s => document.documentElement.dataset.theme === s", arg=scheme)
        page.set_viewport_size({"width": width, "height": 900})
        return page

    return get


def _open(ctx, base_url: str, name: str, typeset):
    page = ctx.new_page()
    page.goto(base_url + name + ".html", wait_until="networkidle")
    typeset(page)
    page.wait_for_function("document.documentElement.dataset.theme !== 'auto'")
    return page


@pytest.mark.parametrize("scheme", ["light", "dark"])
@pytest.mark.parametrize("name", PAGES)
def test_accessibility(reader, name: str, scheme: str) -> None:
    """axe-core finds no serious or critical violation on the page (contrast, text alternatives,
    labels, names of controls, ARIA structure), in light and in dark mode."""
    assert AXE.is_file(), f"{AXE} is missing: run `make assets` (scripts/vendor-assets.sh)"
    page = reader(name, scheme)
    if not page.evaluate("() => 'axe' in window"):
        page.add_script_tag(path=str(AXE))
    found = page.evaluate("o => axe.run(document, o)", AXE_OPTIONS)
    bad = [f"{v['id']} ({v['impact']}, {len(v['nodes'])}x): {v['help']}; first: {v['nodes'][0]['target']}"
           for v in found["violations"] if v["impact"] in SEVERE]
    assert not bad, f"{name} ({scheme}):\n" + "\n".join(bad)


_LAYOUT_JS = """() => {
  const main = document.querySelector("main");
  const say = e => e.tagName.toLowerCase() + (e.id ? "#" + e.id : "") + " '" +
                   (e.textContent || "").trim().replace(/\\s+/g, " ").slice(0, 50) + "'";
  const scrolls = e => ["auto", "scroll"].includes(getComputedStyle(e).overflowX);
  const out = {cut: [], code: [], tables: [], hints: []};
  for (const e of main.querySelectorAll("*")) {
    if (!e.getClientRects().length || e.closest("mjx-assistive-mml")) continue;
    if (!["hidden", "clip"].includes(getComputedStyle(e).overflowX)) continue;
    const math = e.matches(".math, mjx-container") ? e.querySelector("mjx-math") : null;
    if (math) {   // a formula is cut when it passes the edge of this box with no scroll box between
      let s = math.parentElement;
      while (s !== e && !scrolls(s)) s = s.parentElement;
      const r = math.getBoundingClientRect(), b = e.getBoundingClientRect();
      if (s === e && (r.left < b.left - 2 || r.right > b.right + 2)) out.cut.push(say(e));
    } else if (e.scrollWidth > e.clientWidth + 2) out.cut.push(say(e));
  }
  for (const e of main.querySelectorAll("p code, li code")) {
    if (e.getBoundingClientRect().right > e.closest("p, li").getBoundingClientRect().right + 2) out.code.push(say(e));
  }
  for (const t of main.querySelectorAll("table")) {
    if (t.getBoundingClientRect().width > t.parentElement.clientWidth + 2) out.tables.push(say(t));
  }
  for (const e of main.querySelectorAll(".cell_output figure, .pp-explorer")) {
    let s = e;
    while (s && s !== main && !scrolls(s)) s = s.parentElement;
    if (!s || s === main || s.scrollWidth <= s.clientWidth + 2) continue;   // fits its column
    const hint = getComputedStyle(e, "::before").content;
    const cap = e.querySelector(":scope > figcaption, :scope > .pp-explorer-controls");
    if (!hint || hint === "none" || (cap && getComputedStyle(cap).position !== "sticky")) out.hints.push(say(e));
  }
  return out;
}"""


@pytest.mark.parametrize("width", [390, READER_WIDTH])
@pytest.mark.parametrize("name", PAGES)
def test_nothing_cut(reader, name: str, width: int) -> None:
    """At phone (390 px) and laptop (1280 px) width nothing is cut: no content passes the edge of a box
    that clips it (display and inline formulas included: they scroll), inline code wraps, a figure or
    explorer wider than the column says that it scrolls and keeps its caption in view, and at
    1280 px every table fits its column."""
    page = reader(name, "light", width)
    got = page.evaluate(_LAYOUT_JS)
    searches = page.evaluate("() => [...document.querySelectorAll('.search-button__button, input[type=search]')]"
                             ".filter(e => e.getClientRects().length && e.getBoundingClientRect().width > 0).length")
    if width < 1000:
        got.pop("tables")   # a table wider than a phone scrolls in its own box
    faults = {k: v for k, v in got.items() if v}
    assert not faults, f"{name} at {width} px: {faults}"
    assert searches == 1, f"{name} at {width} px shows {searches} search controls, not one"


def _tab_to(page, selector: str, limit: int = 800) -> int:
    """Press Tab until ``selector`` has the focus; the number of presses (fails after ``limit``)."""
    for n in range(1, limit + 1):
        page.keyboard.press("Tab")
        if page.evaluate("s => !!document.activeElement && document.activeElement.matches(s)", selector):
            return n
    raise AssertionError(f"{limit} presses of Tab never reached {selector}")


def test_explorers_from_the_keyboard(browser, typeset, base_url: str) -> None:
    """With the keyboard alone: Tab reaches an explorer's slider on chapter 3 and the arrow keys
    change its frame; Tab reaches the chapter-5 animation's Play button and Enter plays it."""
    ctx = browser.new_context(color_scheme="light", viewport={"width": 1200, "height": 900})
    try:
        page = _open(ctx, base_url, "book/ch3_polar", typeset)
        _tab_to(page, "input.pp-explorer-slider")
        state = "() => document.activeElement.closest('.pp-explorer').dataset.key"
        before = page.evaluate(state)
        at_end = page.evaluate("() => +document.activeElement.value === +document.activeElement.max")
        page.keyboard.press("ArrowLeft" if at_end else "ArrowRight")
        assert page.evaluate(state) != before, "the arrow key did not change the explorer's frame"
        page.close()
        page = _open(ctx, base_url, ANIMATION_PAGE, typeset)
        _tab_to(page, ".animation button[title='Play']")
        img = page.locator(".animation img").first
        first = img.get_attribute("src")
        page.keyboard.press("Enter")
        _advances(page, img, first, "Enter on Play did not advance the animation")
    finally:
        ctx.close()
