"""The whole book as one PDF: the single-page HTML printed by Debian's chromium.

``make pdf`` runs ``jupyter-book build . --builder singlehtml`` (into ``_build/singlehtml``)
and then this script, which

1. serves that page on 127.0.0.1 and opens it in chromium (Playwright, no network);
2. waits until MathJax has typeset every formula (``MathJax.startup.promise``) and the
   fonts are loaded; a formula left as TeX is an error;
3. prepares the page for paper (``scripts/pdf/print.css`` and :data:`PREPARE_JS`): a title
   page with the version (``pputils.__version__``), a table of contents, a page break
   before every chapter, no theme chrome; each explorer keeps its default frame and the
   chapter-5 animation its first frame, with a note that the site and the notebooks
   have the interactive version;
4. prints it twice: the first print gives the page of every chapter and section (the
   named destinations of the table of contents' links, read with poppler's ``pdfinfo
   -dests``), the second writes those page numbers into the table of contents.

Output: ``_build/pdf/book.pdf``, copied into the site as ``_build/html/pp-unicycle.pdf``
(the front page links it) when the site is built. ``tests/pdf_checks.py`` checks it.

Usage::

    python scripts/pdf.py [--site _build/singlehtml] [--out _build/pdf/book.pdf]
"""
from __future__ import annotations

import argparse
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

import pputils
from pputils.interactive.explorer import link_pdf

ROOT = Path(__file__).resolve().parents[1]
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]
THESIS = ("M. Zambelli, <i>Posture regulation for unicycle-like robots with prescribed performance "
          "guarantees</i>, MSc thesis, KTH Royal Institute of Technology and University of Padova, 2013")
FOOTER = ('<div style="font-size:8px;width:100%;text-align:center;color:#555;font-family:sans-serif">'
          '<span class="pageNumber"></span></div>')


def toc_parts(toc: Path) -> list[dict]:
    """``[{"caption": str, "numbered": bool, "files": [docname, ...]}, ...]`` from ``_toc.yml``.

    Sections listed under a chapter belong to it (they are not chapters of their own).
    """
    data = yaml.safe_load(toc.read_text())
    parts = data.get("parts") or [{"caption": "", "chapters": data.get("chapters", [])}]
    out = []
    for part in parts:
        files = [str(ch["file"]).removesuffix(".md").removesuffix(".ipynb") for ch in part.get("chapters", [])]
        out.append({"caption": part.get("caption", ""), "numbered": bool(part.get("numbered")), "files": files})
    return out


def release_date(changelog: Path = ROOT / "CHANGELOG.md") -> str:
    """The date of the changelog's entry for this version ("" when there is none)."""
    m = re.search(r"^## " + re.escape(pputils.__version__) + r" \((\d{4}-\d{2}-\d{2})\)",
                  changelog.read_text() if changelog.is_file() else "", flags=re.M)
    return m.group(1) if m else ""


def commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


# Runs in the page once MathJax is done. Argument: {title, subtitle, meta, fine, parts, note_explorer, note_anim}.
# Returns the table of contents as [{id, level, text}] (the ids are link targets, hence PDF destinations).
PREPARE_JS = r"""(args) => {
  const article = document.querySelector("article.bd-article") || document.querySelector("main") || document.body;
  // the explorers' frame data is not printed: drop it (tens of MB)
  document.querySelectorAll("script.pp-explorer-data").forEach(e => e.remove());
  const esc = s => s.replace(/[&<>"]/g, c => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}[c]));
  const headingText = h => {
    const c = h.cloneNode(true);
    c.querySelectorAll(".headerlink").forEach(e => e.remove());
    return c.textContent.replace(/\s+/g, " ").trim();
  };
  // chapters: the section that follows each <span id="document-NAME"> of the single page
  const chapters = {};
  document.querySelectorAll('span[id^="document-"]').forEach(span => {
    let sec = span.nextElementSibling;
    while (sec && sec.tagName !== "SECTION") sec = sec.nextElementSibling;
    if (sec) chapters[span.id.slice("document-".length)] = sec;
  });
  // the root page's own text (its heading, the links to the site's PDF) gives way to the title page
  const firstDoc = document.querySelector('span[id^="document-"]');
  const wrapper = firstDoc && firstDoc.closest(".toctree-wrapper");
  if (wrapper) [...wrapper.parentElement.children].forEach(e => { if (!e.classList.contains("toctree-wrapper")) e.classList.add("pp-root-hidden"); });
  // section ids repeat across the pages of the single page ("exercises"): the contents link
  // to ids of their own, set on the headings, which become the PDF's named destinations
  let serial = 0;
  const target = h => {            // the heading block itself: an inline anchor may stay on the page before
    if (!h.id) h.id = `pp-toc-${++serial}`;
    return h.id;
  };
  const toc = [], missing = [];
  let html = '<nav class="pp-toc"><h1>Contents</h1><ol>';
  for (const part of args.parts) {
    if (part.caption) html += `<li class="pp-toc-part">${esc(part.caption)}</li>`;
    for (const doc of part.files) {
      const sec = chapters[doc];
      if (!sec) { missing.push(doc); continue; }
      sec.classList.add("pp-chapter");
      const h = sec.querySelector("h1, h2, h3"), id = target(h);
      toc.push({id, level: 1, text: headingText(h)});
      html += `<li class="pp-toc-entry pp-toc-l1"><a class="pp-toc-title" href="#${id}">${esc(headingText(h))}</a>`
            + `<span class="pp-toc-dots"></span><span class="pp-toc-page" data-target="${id}">000</span></li>`;
      for (const sub of sec.querySelectorAll(":scope > section")) {
        const sh = sub.querySelector(":scope > h1, :scope > h2, :scope > h3, :scope > h4");
        if (!sh) continue;
        const sid = target(sh);
        toc.push({id: sid, level: 2, text: headingText(sh)});
        html += `<li class="pp-toc-entry pp-toc-l2"><a class="pp-toc-title" href="#${sid}">${esc(headingText(sh))}</a>`
              + `<span class="pp-toc-dots"></span><span class="pp-toc-page" data-target="${sid}">000</span></li>`;
      }
    }
  }
  html += "</ol></nav>";
  const front = document.createElement("div");
  front.innerHTML = `<section class="pp-title-page"><h1 class="pp-title">${esc(args.title)}</h1>`
    + `<div class="pp-subtitle">${args.subtitle}</div><div class="pp-meta">${args.meta}</div>`
    + `<div class="pp-fine">${args.fine}</div></section>` + html;
  article.prepend(...front.children);
  // explorers: the default frame stays, the sliders go, a note says where they live
  document.querySelectorAll(".pp-explorer").forEach(ex => {
    const vals = [...ex.querySelectorAll(".pp-explorer-param")].map(
      p => `${p.querySelector("code").textContent} = ${p.querySelector("output").textContent}`).join(", ");
    const note = document.createElement("div");
    note.className = "pp-print-note";
    note.textContent = args.note_explorer.replace("{values}", vals);
    ex.appendChild(note);
  });
  document.querySelectorAll(".animation").forEach(an => {
    const note = document.createElement("div");
    note.className = "pp-print-note";
    note.textContent = args.note_anim;
    an.appendChild(note);
  });
  return {toc, missing};
}"""


#: Width of the printed text in CSS pixels: A4 (210 mm) minus the 16 mm margins, at 96 px per inch.
CONTENT_PX = round((210 - 2 * 16) / 25.4 * 96)

# Wide tables and display formulas (MathJax does not break lines) are scaled down one by one
# to the text width, so that chromium does not shrink the whole book. Returns how many.
FIT_JS = r"""(width) => {
  let n = 0;
  for (const e of document.querySelectorAll('article.bd-article table, article.bd-article mjx-container[display="true"]')) {
    if (e.parentElement.closest("table, mjx-container")) continue;
    const r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > width + 1) {
      e.style.zoom = Math.max(0.4, (width - r.left) / r.width * 0.99).toFixed(3);
      n++;
    }
  }
  return n;
}"""

# Elements of the article whose right edge passes the text width (with the page laid out at it).
OVERFLOW_JS = r"""(width) => {
  const out = [];
  for (const e of document.querySelectorAll("article.bd-article *")) {
    const r = e.getBoundingClientRect();
    if (r.width === 0 || r.right <= width + 2) continue;
    if (e.parentElement && e.parentElement.getBoundingClientRect().right > width + 2) continue;  // report the outermost
    const sec = e.closest("section[id]");
    out.push(`${e.tagName.toLowerCase()}.${[...e.classList].join(".")} in #${sec ? sec.id : "?"}: ${Math.round(r.right)} px`);
  }
  return out;
}"""


# Makes every image of the article load at once and waits for them; returns how many are shown
# and which of them (their alt text, or src) did not load (naturalWidth 0).
IMAGES_JS = r"""async () => {
  const imgs = [...document.querySelectorAll("article.bd-article img")].filter(i => i.getClientRects().length);
  imgs.forEach(i => { i.loading = "eager"; });
  await Promise.all(imgs.map(i => i.decode().catch(() => null)));
  const broken = imgs.filter(i => !i.naturalWidth).map(i => i.alt || i.getAttribute("src") || "(no src)");
  const raster = imgs.filter(i => !/^data:image\/svg|\.svg(\?|$)/.test(i.currentSrc));
  return {shown: imgs.length, raster: raster.length, broken,
          explorers: imgs.filter(i => i.matches(".pp-explorer-frame") && i.naturalWidth).length};
}"""

# Boxes that print with nothing in them (code or output blocks without text, image or formula).
EMPTY_JS = r"""() => [...document.querySelectorAll(
    "article.bd-article div.cell_output, article.bd-article div.output, article.bd-article pre, article.bd-article div.highlight")]
  .filter(e => e.getClientRects().length && e.getBoundingClientRect().height > 8 && !e.textContent.trim()
               && !e.querySelector("img, svg, canvas, mjx-container, iframe"))
  .map(e => `${e.tagName.toLowerCase()}.${[...e.classList].join(".")} in #${(e.closest("section[id]") || {}).id}: `
            + `${Math.round(e.getBoundingClientRect().height)} px`)"""


def destinations(pdf: Path) -> dict[str, int]:
    """Named destinations of ``pdf`` (chromium names them after the link targets' ids) -> page."""
    out = subprocess.run(["pdfinfo", "-dests", str(pdf)], capture_output=True, text=True, check=True).stdout
    dests = {}
    for line in out.splitlines():
        m = re.match(r"\s*(\d+)\s+\[.*?\]\s+\"(.*)\"\s*$", line) or re.match(r"\s*(\d+)\s+\[.*?\]\s+(\S+)\s*$", line)
        if m:
            dests[m.group(2)] = int(m.group(1))
    return dests


def pages_of(pdf: Path) -> int:
    out = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True).stdout
    return int(re.search(r"^Pages:\s+(\d+)", out, flags=re.M).group(1))


def build_pdf(site: Path, out: Path, toc: Path, config: Path) -> dict:
    """Print ``site/index.html`` to ``out``; returns timings and the table of contents."""
    from playwright.sync_api import sync_playwright

    if not (site / "index.html").is_file():
        sys.exit(f"pdf: no single-page HTML at {site} (jupyter-book build . --builder singlehtml)")
    for tool in ("chromium", "pdfinfo"):
        if shutil.which(tool) is None:
            sys.exit(f"pdf: `{tool}` not found: apt-get install chromium poppler-utils")
    cfg = yaml.safe_load(config.read_text())
    version, date, sha = pputils.__version__, release_date(), commit()
    args = {
        "title": cfg.get("title", "pp-unicycle"),
        "subtitle": f"A reproducible companion to {THESIS}",
        "meta": f"{cfg.get('author', '')}<br>Version {version}" + (f" ({date})" if date else "")
                + f"<br>pputils {version}",
        "fine": ("This PDF is printed from the book's website. The website and the notebooks have the "
                 "interactive version: the figures' explorers (sliders over precomputed frames on the site, "
                 "live widgets in a kernel) and the chapter-5 animation; here each shows its default view."
                 + (f"<br>Built from commit {sha}." if sha else "")
                 + "<br>Text and code: MIT license, pp-unicycle contributors. Cite with CITATION.cff."),
        "parts": toc_parts(toc),
        "note_explorer": ("Printed: the default frame ({values}). On the website and in the notebook this "
                          "figure is interactive (sliders)."),
        "note_anim": "Printed: the first frame. The animation plays on the website and in the notebook.",
    }
    css = (ROOT / "scripts" / "pdf" / "print.css").read_text()

    # The single page is written at the root document's path (book/index.html) but its
    # links are relative to the site's root: serve it as /book.html.
    redirect = re.search(r'url=([^"]+)"', (site / "index.html").read_text())
    single = site / (redirect.group(1) if redirect else "index.html")

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *a) -> None:
            pass

        def translate_path(self, path: str) -> str:
            return str(single) if path.split("?")[0] == "/book.html" else super().translate_path(path)

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_port}/book.html"
    times = {}
    t0 = time.perf_counter()
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=FLAGS)
        page = browser.new_page(viewport={"width": 1000, "height": 1400})
        errors: list[str] = []
        page.on("pageerror", lambda e: "THEBE_JS_URL" in str(e.message) or errors.append(str(e.message)))  # jupyter-book's
        page.route(re.compile(r"^(?!http://127\.0\.0\.1|data:|blob:).*"), lambda r: r.abort())  # offline
        page.goto(url, wait_until="networkidle", timeout=180_000)
        if page.locator(".math").count():
            page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=60_000)
            page.evaluate("MathJax.startup.promise")
        page.evaluate("document.fonts.ready.then(() => true)")
        raw = page.evaluate("() => [...document.querySelectorAll('.math')]"
                            ".filter(e => !e.querySelector('mjx-container')).map(e => e.textContent.slice(0, 60))")
        if raw:
            sys.exit(f"pdf: {len(raw)} formulas not typeset by MathJax, e.g. {raw[:3]}")
        times["load_s"] = time.perf_counter() - t0
        page.add_style_tag(content=css)
        prep = page.evaluate(PREPARE_JS, args)
        code = page.evaluate("() => [...document.querySelectorAll('pre')].map(e => e.textContent).join('\\n')")
        if prep["missing"]:
            sys.exit(f"pdf: pages of _toc.yml missing from the single page: {prep['missing']}")
        page.emulate_media(media="print")
        # every printed image loads now (the site's lazy loading would leave those far below
        # unloaded): one that did not load would print as its alt text
        images = page.evaluate(IMAGES_JS)
        if images["broken"]:
            sys.exit(f"pdf: {len(images['broken'])} of {images['shown']} images did not load, e.g. {images['broken'][:3]}")
        empty = page.evaluate(EMPTY_JS)
        # chromium shrinks every page when anything is wider than the paper: find such elements
        page.set_viewport_size({"width": CONTENT_PX, "height": 1400})
        fitted = page.evaluate(FIT_JS, CONTENT_PX)
        overflow = page.evaluate(OVERFLOW_JS, CONTENT_PX)
        if overflow:
            print(f"pdf: {len(overflow)} elements wider than the page (chromium shrinks the whole book to fit "
                  f"them): {overflow[:5]}", file=sys.stderr)
        if os.environ.get("PP_PDF_DUMP"):       # debugging: the prepared page
            Path(os.environ["PP_PDF_DUMP"]).write_text(page.content())
        opts = dict(format="A4", print_background=True, outline=True, tagged=True, display_header_footer=True,
                    header_template="<span></span>", footer_template=FOOTER,
                    margin={"top": "16mm", "bottom": "18mm", "left": "16mm", "right": "16mm"})
        with tempfile.TemporaryDirectory() as tmp:
            first = Path(tmp) / "first.pdf"
            t1 = time.perf_counter()
            page.pdf(path=str(first), **opts)
            times["print1_s"] = time.perf_counter() - t1
            dests = destinations(first)
            where = {e["id"]: dests.get(e["id"]) for e in prep["toc"]}
            lost = [i for i, n in where.items() if n is None]
            if lost:
                shutil.copyfile(first, out.with_suffix(".pass1.pdf"))
                sys.exit(f"pdf: no page found for {len(lost)} table-of-contents entries, e.g. {lost[:3]}")
            page.evaluate("(where) => document.querySelectorAll('.pp-toc-page').forEach("
                          "e => { e.textContent = where[e.dataset.target]; })", where)
            t2 = time.perf_counter()
            out.parent.mkdir(parents=True, exist_ok=True)
            page.pdf(path=str(out), **opts)
            times["print2_s"] = time.perf_counter() - t2
            n1 = pages_of(first)
        browser.close()
    server.shutdown()
    n = pages_of(out)
    if n != n1:
        sys.exit(f"pdf: the page count changed between the two prints ({n1} -> {n}): page numbers would be wrong")
    moved = {i: p for i, p in destinations(out).items() if i in where and where[i] != p}
    if moved:
        sys.exit(f"pdf: {len(moved)} table-of-contents entries moved in the second print, e.g. {list(moved)[:3]}")
    if errors:
        print(f"pdf: page errors while printing (not fatal): {errors[:3]}", file=sys.stderr)
    times["total_s"] = time.perf_counter() - t0
    (out.parent / "code.txt").write_text(code)    # for the raw-TeX check of tests/pdf_checks.py
    return {"pages": n, "images": images, "empty": empty, "fitted": fitted, "overflow": overflow, "toc": [dict(e, page=where[e["id"]]) for e in prep["toc"]], "times": times}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--site", type=Path, default=ROOT / "_build" / "singlehtml")
    ap.add_argument("--out", type=Path, default=ROOT / "_build" / "pdf" / "book.pdf")
    ap.add_argument("--toc", type=Path, default=ROOT / "_toc.yml")
    ap.add_argument("--config", type=Path, default=ROOT / "_config.yml")
    ap.add_argument("--copy-to", type=Path, default=ROOT / "_build" / "html" / "pp-unicycle.pdf",
                    help="copy the PDF here when its folder exists (the site links it)")
    a = ap.parse_args(argv)
    info = build_pdf(a.site, a.out, a.toc, a.config)
    (a.out.parent / "toc.json").write_text(json.dumps(info, indent=1))
    if a.copy_to and a.copy_to.parent.is_dir():
        shutil.copyfile(a.out, a.copy_to)
        link_pdf(a.copy_to.parent)   # the front page's link, dead until now
    t = info["times"]
    print(f"pdf: {a.out.relative_to(ROOT) if a.out.is_relative_to(ROOT) else a.out}: {info['pages']} pages, "
          f"{a.out.stat().st_size / 1e6:.1f} MB, {info['fitted']} wide tables/formulas scaled to fit; load {t['load_s']:.0f} s, prints {t['print1_s']:.0f} + "
          f"{t['print2_s']:.0f} s, total {t['total_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
