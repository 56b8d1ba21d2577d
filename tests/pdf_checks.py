"""Checks of the book's PDF (``_build/pdf/book.pdf``, written by ``make pdf``).

Not collected by ``pytest tests`` (the file name does not start with ``test_``):
``scripts/test.sh`` runs it after ``make pdf``. Text is extracted with poppler's
``pdftotext``. Environment: ``PP_PDF`` (default ``_build/pdf/book.pdf``).
"""
from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
from functools import lru_cache
from pathlib import Path

import pytest

import pputils

ROOT = Path(__file__).resolve().parents[1]
PDF = Path(os.environ.get("PP_PDF", ROOT / "_build" / "pdf" / "book.pdf"))
#: Plausible length of the book in A4 pages (about 120 for 0.1.0 with 11 files in _toc.yml; a lost
#: chapter is 5-35 pages; more than 300 means something prints far too large).
MIN_PAGES, MAX_PAGES = 90, 300
#: TeX that MathJax would have replaced: in the PDF's text it means an untypeset formula.
RAW_TEX = re.compile(r"\$\$|\\\(|\\\)|\\\[|\\\]|\\(?:frac|begin|end|mathrm|left|right|dot|hat|tilde|rho|gamma|"
                     r"varepsilon|theta|omega|alpha|sqrt|cdot|le|ge)\b")


def _site_checks():
    """The browser suite's module: its FIGURES list is the single list of thesis figures."""
    spec = importlib.util.spec_from_file_location("site_checks", ROOT / "tests" / "browser" / "site_checks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@lru_cache(maxsize=None)
def pages() -> list[str]:
    if not PDF.is_file():
        pytest.fail(f"no PDF at {PDF}: run `make pdf`")
    text = subprocess.run(["pdftotext", "-layout", str(PDF), "-"], capture_output=True, text=True,
                          check=True).stdout
    return text.split("\f")[:-1] if text.endswith("\f") else text.split("\f")


def page_count() -> int:
    out = subprocess.run(["pdfinfo", str(PDF)], capture_output=True, text=True, check=True).stdout
    return int(re.search(r"^Pages:\s+(\d+)", out, flags=re.M).group(1))


def test_page_count() -> None:
    n = page_count()
    assert n == len(pages())
    assert MIN_PAGES <= n <= MAX_PAGES, f"{n} pages, expected {MIN_PAGES}-{MAX_PAGES}"


def test_nothing_wider_than_the_page() -> None:
    """A wider element makes chromium shrink every page (small print, figures unreadable)."""
    overflow = json.loads((PDF.parent / "toc.json").read_text())["overflow"]
    assert not overflow, f"wider than the page (fix the print CSS, scripts/pdf/print.css): {overflow[:5]}"


def test_no_blank_pages() -> None:
    """Every page has more than its page number (a blank page means a stray break or overflow)."""
    blank = [i for i, page in enumerate(pages(), 1) if len(page.split()) <= 1]
    assert not blank, f"blank pages: {blank}"


def test_title_page_carries_the_version() -> None:
    first = " ".join(pages()[0].split())
    assert f"Version {pputils.__version__}" in first and f"pputils {pputils.__version__}" in first, first[:300]
    assert "Zambelli" in first


def test_contents_with_page_numbers() -> None:
    """The contents list every chapter of _toc.yml with the page on which it starts."""
    toc = json.loads((PDF.parent / "toc.json").read_text())["toc"]
    chapters = [e for e in toc if e["level"] == 1]
    spec = importlib.util.spec_from_file_location("pdf_script", ROOT / "scripts" / "pdf.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    files = [f for part in script.toc_parts(ROOT / "_toc.yml") for f in part["files"]]
    assert len(chapters) == len(files) and files, "a chapter of _toc.yml is missing from the contents"
    text = pages()
    for e in toc:                                   # chapters and their sections
        words = e["text"].split()[:4]
        body = " ".join(text[e["page"] - 1].split())
        assert " ".join(words) in body, f"{e['text']!r} is not on page {e['page']}"
    contents = " ".join(" ".join(p.split()) for p in text[1:4])
    for e in chapters:
        assert re.search(re.escape(e["text"][:30]) + r".*?\b" + str(e["page"]) + r"\b", contents), \
            f"contents lack {e['text']!r} ... {e['page']}"


def test_every_thesis_figure_number() -> None:
    text = " ".join(" ".join(p.split()) for p in pages())
    figures = [n for nums in _site_checks().FIGURES.values() for n in nums]
    missing = [n for n in figures if not re.search(r"Figure " + re.escape(n) + r"\b", text)]
    assert not missing, f"figure numbers missing from the PDF: {missing}"
    assert figures[0] == "2.1" and figures[-1] == "5.6"


def test_no_raw_tex() -> None:
    """No TeX in the printed text, except inside code (matplotlib labels, generated markdown):
    a line with TeX must be a line of one of the code blocks (``code.txt``, by scripts/pdf.py)."""
    code = " ".join((PDF.parent / "code.txt").read_text().split())
    hits, in_code = {}, 0
    for i, page in enumerate(pages(), 1):
        for line in page.splitlines():
            if RAW_TEX.search(line):
                if " ".join(line.split()) in code:
                    in_code += 1
                else:
                    hits.setdefault(i, []).append(line.strip()[:80])
    assert not hits, f"raw TeX in the PDF text outside code (page: lines): {hits}"


def test_back_matter() -> None:
    text = " ".join(" ".join(p.split()) for p in pages())
    assert "Errata of the thesis" in text
    assert "References" in text
    assert re.search(r"Martina Zambelli\. Posture regulation for unicycle-like robots", text), "no bibliography"


def test_explorers_print_their_default_frame() -> None:
    text = " ".join(" ".join(p.split()) for p in pages())
    assert text.count("Printed: the default frame") >= 20, "explorer notes missing"
    assert "for full control" not in text    # the site's note about the sliders is not printed


def test_every_image_printed() -> None:
    """Each image the page showed is an image of the PDF (chromium prints a broken one as its alt
    text; scripts/pdf.py stops when one did not load), and each explorer printed its frame."""
    images = json.loads((PDF.parent / "toc.json").read_text())["images"]
    assert not images["broken"], images["broken"][:5]
    rows = subprocess.run(["pdfimages", "-list", str(PDF)], capture_output=True, text=True, check=True).stdout
    printed = sum(1 for row in rows.splitlines()[2:] if row.split()[2:3] == ["image"])
    assert printed >= images["raster"] > 0, f"{printed} images in the PDF, {images['raster']} shown in the page"
    notes = " ".join(" ".join(p.split()) for p in pages()).count("Printed: the default frame")
    assert images["explorers"] == notes, f"{images['explorers']} explorer frames loaded for {notes} explorers"


def test_no_empty_boxes() -> None:
    """No code or output box prints empty (a tall blank frame at a page's end)."""
    empty = json.loads((PDF.parent / "toc.json").read_text())["empty"]
    assert not empty, f"{len(empty)} empty boxes: {empty[:5]}"
