"""Link check of the built site: every local link and anchor resolves, no link leaves for a host
the site does not need.

Usage (a stage of ``scripts/test.sh``)::

    python scripts/links.py [_build/html]

Reads every page of the site (plain Python, no browser): each ``href``/``src`` to a
local file must name a file of the site, each ``#fragment`` an ``id`` (or ``<a name>``) of its
target page, and each explorer's frames (named in its data, fetched by its script) must be
files in ``_explorer/``. Links to other hosts are listed; only :data:`HOSTS` may be linked.
Exit status 1 with the list of faults, else a one-line summary.
"""
from __future__ import annotations

import html.parser
import json
import re
import sys
from functools import lru_cache
from pathlib import Path
from urllib.parse import unquote, urlsplit

ROOT = Path(__file__).resolve().parents[1]
#: hosts the site may link: the DOIs of the bibliography (doi.org), nothing else
HOSTS = {"doi.org"}
_SKIP = ("data:", "mailto:", "javascript:", "blob:", "about:")
_EXPLORER = re.compile(r'<div class="pp-explorer" [^>]*?data-folder="([^"]+)".*?'
                       r'<script type="application/json" class="pp-explorer-data">(.*?)</script>', re.S)


class _Page(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list) -> None:
        a = dict(attrs)
        self.ids.update(v for k, v in attrs if k == "id" or (k == "name" and tag == "a") if v)
        for key in ("href", "src"):
            if a.get(key) and not (tag == "link" and a.get("rel") in ("preconnect", "dns-prefetch")):
                self.links.append(a[key])


@lru_cache(maxsize=None)
def parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    return page


def pages(site: Path) -> list[Path]:
    """The site's pages (not the theme's templates, copied into ``_static/`` as they are)."""
    return [p for p in sorted(site.rglob("*.html")) if "_static" not in p.relative_to(site).parts]


def check(site: Path) -> tuple[list[str], dict[str, int], int]:
    """``(faults, {external host: links}, links checked)`` of the site in ``site``."""
    faults, hosts, n = [], {}, 0
    for path in pages(site):
        rel = path.relative_to(site)
        page = parse(path)
        for link in page.links:
            n += 1
            if link.startswith(_SKIP) or link == "#":
                continue
            url = urlsplit(link)
            if url.scheme or url.netloc:
                host = url.hostname or ""
                hosts[host] = hosts.get(host, 0) + 1
                if host not in HOSTS:
                    faults.append(f"{rel}: link to a host the site does not need: {link}")
                continue
            target = (path.parent / unquote(url.path)).resolve() if url.path else path
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file() or not target.is_relative_to(site.resolve()):
                faults.append(f"{rel}: broken link {link}")
            elif url.fragment and target.suffix == ".html" and unquote(url.fragment) not in parse(target).ids:
                faults.append(f"{rel}: no anchor #{url.fragment} in {target.relative_to(site.resolve())}")
        for folder, data in _EXPLORER.findall(path.read_text(encoding="utf-8", errors="replace")):
            for frame in json.loads(data)["frames"].values():
                n += bool(frame["src"])
                if frame["src"] and not (site / "_explorer" / folder / frame["src"]).is_file():
                    faults.append(f"{rel}: explorer frame missing: _explorer/{folder}/{frame['src']}")
    return faults, hosts, n


def main(argv: list[str]) -> int:
    site = Path(argv[0]) if argv else ROOT / "_build" / "html"
    if not (site / "index.html").is_file():
        sys.exit(f"links: no built site at {site} (make book)")
    faults, hosts, n = check(site)
    for fault in faults:
        print(fault)
    print(f"links: {n} links, frames and anchors in {len(pages(site))} pages; "
          f"{len(faults)} faults; external hosts: {dict(sorted(hosts.items())) or 'none'}")
    return 1 if faults else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
