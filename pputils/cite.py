"""BibTeX for citing the project and the thesis, read from the checkout's sources (the book's
"How to cite" page prints it): the book's entry is made from ``CITATION.cff``, the thesis'
entry is the one of ``book/references.bib``, as written there. Needs PyYAML and a checkout.
"""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CFF = ROOT / "CITATION.cff"
BIB = ROOT / "book" / "references.bib"
#: BibTeX key of the project's entry; the thesis' key is the bibliography's
KEY, THESIS = "ppunicycle", "zambelli2013"


def bib_entry(key: str, bib: Path = BIB) -> str:
    """The entry ``key`` of ``bib``, as written there (``@type{key,`` to its closing ``}`` line)."""
    m = re.search(r"^@\w+\{" + re.escape(key) + r",.*?^\}", bib.read_text(), flags=re.M | re.S)
    if m is None:
        raise ValueError(f"no entry {key!r} in {bib}")
    return m.group(0)


def book_entry(cff: Path = CFF) -> str:
    """A ``@software`` entry from the citation file's title, authors, version, date and URL."""
    import yaml

    c = yaml.safe_load(cff.read_text())
    names = ["{" + a["name"] + "}" if "name" in a else f"{a['family-names']}, {a['given-names']}"
             for a in c["authors"]]
    fields = {"author": " and ".join(names), "title": c["title"], "version": c["version"],
              "year": str(c["date-released"])[:4], "url": c.get("repository-code") or c.get("url"),
              "license": c.get("license")}
    body = ",\n".join(f"  {k:<7} = {{{v}}}" for k, v in fields.items() if v)
    return f"@software{{{KEY},\n{body}\n}}"


def bibtex() -> str:
    """The two entries: the project (from ``CITATION.cff``), then the thesis (from the .bib)."""
    return f"{book_entry()}\n\n{bib_entry(THESIS)}"
