"""Sphinx extension: what a screen reader and a phone need from the built pages (issue 25).

* every figure's image gets its caption as text alternative (myst-nb writes the image's file name);
* every explorer's frame gets the caption of the figure it explores;
* the "Show code cell source" toggles are named by their visible text (myst-nb labels them
  "Toggle hidden content", which a speech-input user cannot say);
* the bibliography's list loses its ``role="list"``: its children are anchors, not list items.

The pages' colours and layout are in ``_static/`` (``pp-reading.css``, dark mode and figures); one search button
(:func:`one_search_button` and ``html_sidebars`` in ``_config.yml``). ``tests/browser/site_checks.py`` scans every page with
axe-core in light and dark mode and checks the layout at 390 and 1280 px.
"""
from __future__ import annotations

import html
import re

_EXPLORER_ALT = re.compile(r'(<div class="pp-explorer" [^>]*?data-figure="([^"]+)"[^>]*>.*?'
                           r'<img class="pp-explorer-frame" alt=")([^"]*)(")', re.S)


def _caption(figure) -> str:
    from docutils import nodes

    caps = list(figure.findall(nodes.caption))
    return " ".join(caps[0].astext().split()) if caps else ""


def describe_images(app, doctree, docname: str) -> None:
    """Caption → ``alt`` of each figure's image (unless the author wrote one) and of each explorer's frame."""
    from docutils import nodes

    numbers = app.env.toc_fignumbers.get(docname, {}).get("figure", {})
    captions = {}
    for fig in doctree.findall(nodes.figure):
        text = _caption(fig)
        for img in fig.findall(nodes.image):
            if text and (not img.get("alt") or img["alt"].lower().endswith((".png", ".svg", ".jpg"))):
                img["alt"] = text
        for fid in fig["ids"]:
            if fid in numbers and text:
                captions[".".join(map(str, numbers[fid]))] = text
    for node in doctree.findall(nodes.raw):
        src = node.astext()
        if 'class="pp-explorer-frame"' not in src:
            continue

        def alt(m) -> str:
            cap = captions.get(m.group(2))
            return m.group(0) if not cap else f"{m.group(1)}{m.group(3)}: {html.escape(cap)}{m.group(4)}"

        node.replace(node.children[0], nodes.Text(_EXPLORER_ALT.sub(alt, src)))


_SUMMARY = '<summary aria-label="Toggle hidden content">'


def name_controls(app, pagename, templatename, context, doctree) -> None:
    """Toggles named by their own text; the bibliography's list without a list role."""
    body = context.get("body")
    if isinstance(body, str):
        context["body"] = body.replace(_SUMMARY, "<summary>").replace(
            '<div role="list" class="citation-list">', '<div class="citation-list">')


def one_search_button(app, config) -> None:
    """The header's search button only: no search field in the theme's top bar as well."""
    config.html_theme_options["navbar_persistent"] = []


def setup(app) -> dict:
    app.connect("config-inited", one_search_button)
    app.connect("doctree-resolved", describe_images)
    app.connect("html-page-context", name_controls)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
