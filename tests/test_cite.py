"""The "How to cite" page (book/cite.ipynb): its BibTeX is pputils.cite.bibtex(), made from
CITATION.cff and book/references.bib, and the two sources agree on the thesis."""
from __future__ import annotations

import json

import pytest
import yaml

from pputils import cite


def test_the_page_prints_the_sources_bibtex() -> None:
    nb = json.loads((cite.ROOT / "book" / "cite.ipynb").read_text())
    printed = ["".join(o["text"]) for c in nb["cells"] if c["cell_type"] == "code" for o in c["outputs"]
               if o.get("name") == "stdout"]
    assert printed == [cite.bibtex() + "\n"]


def test_book_entry_from_citation_cff() -> None:
    cff = yaml.safe_load(cite.CFF.read_text())
    entry = cite.book_entry()
    assert entry.startswith("@software{ppunicycle,\n") and entry.endswith("\n}")
    for value in (cff["title"], cff["version"], str(cff["date-released"])[:4], cff["authors"][0]["name"]):
        assert f"{{{value}}}" in entry, value


def test_citation_cff_and_bibliography_agree_on_the_thesis() -> None:
    thesis = next(r for r in yaml.safe_load(cite.CFF.read_text())["references"] if r["type"] == "thesis")
    entry = cite.bib_entry(cite.THESIS)
    assert entry.startswith("@mastersthesis{zambelli2013,")
    author = thesis["authors"][0]
    for field, value in [("title", thesis["title"]), ("year", thesis["year"]), ("school", thesis["institution"]["name"]),
                         ("author", f"{author['family-names']}, {author['given-names']}")]:
        assert f"{field:<7} = {{{value}}}" in entry, field


def test_unknown_key_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="no entry 'nobody1999'"):
        cite.bib_entry("nobody1999")
