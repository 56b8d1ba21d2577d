"""scripts/links.py (the link check of the built site, a stage of scripts/test.sh) on a small
site made here: each kind of fault is found, and a sound site has none."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("links", ROOT / "scripts" / "links.py")
links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(links)


def _site(tmp_path: Path, body: str, frames: dict | None = None) -> Path:
    (tmp_path / "book").mkdir()
    (tmp_path / "index.html").write_text('<a href="book/a.html#top">start</a>')
    (tmp_path / "book" / "b.html").write_text('<h1 id="b1">B</h1><a name="old"></a>')
    explorer = ""
    if frames is not None:
        (tmp_path / "_explorer" / "ppx-1").mkdir(parents=True)
        (tmp_path / "_explorer" / "ppx-1" / "0.png").write_bytes(b"png")
        explorer = ('<div class="pp-explorer" id="ppx-1" data-folder="ppx-1"><img>'
                    f'<script type="application/json" class="pp-explorer-data">{json.dumps({"frames": frames})}</script></div>')
    (tmp_path / "book" / "a.html").write_text(f'<p id="top">{body}</p>{explorer}')
    return tmp_path


def test_a_sound_site_has_no_fault(tmp_path: Path) -> None:
    site = _site(tmp_path, '<a href="b.html#b1">b</a> <a href="b.html#old">old</a> <a href="#top">up</a> '
                           '<a href="https://doi.org/10.1/x">doi</a> <img src="data:image/png;base64,AA">',
                 frames={"0": {"src": "0.png"}, "1": {"src": None}})
    faults, hosts, n = links.check(site)
    assert faults == [] and hosts == {"doi.org": 1} and n == 7


def test_each_kind_of_fault_is_found(tmp_path: Path) -> None:
    site = _site(tmp_path, '<a href="../pp-unicycle.pdf">pdf</a> <a href="b.html#nowhere">b</a> '
                           '<script src="https://cdn.example.org/x.js"></script>',
                 frames={"0": {"src": "0.png"}, "1": {"src": "1.png"}})
    faults, hosts, _ = links.check(site)
    assert hosts == {"cdn.example.org": 1}
    assert faults == ["book/a.html: broken link ../pp-unicycle.pdf",
                      "book/a.html: no anchor #nowhere in book/b.html",
                      "book/a.html: link to a host the site does not need: https://cdn.example.org/x.js",
                      "book/a.html: explorer frame missing: _explorer/ppx-1/1.png"]


def test_front_page_links_the_pdf_only_when_it_exists(tmp_path: Path) -> None:
    from pputils.interactive.explorer import _PDF_OFF, _PDF_ON, link_pdf

    (tmp_path / "book").mkdir()
    index = tmp_path / "book" / "index.html"
    index.write_text(f"<p>{_PDF_ON}pp-unicycle.pdf</a></p>")
    assert not link_pdf(tmp_path) and index.read_text() == f"<p>{_PDF_OFF}pp-unicycle.pdf</a></p>"
    assert links.check(tmp_path)[0] == []
    (tmp_path / "pp-unicycle.pdf").write_bytes(b"%PDF-")
    assert link_pdf(tmp_path) and index.read_text() == f"<p>{_PDF_ON}pp-unicycle.pdf</a></p>"
    assert links.check(tmp_path)[0] == []
