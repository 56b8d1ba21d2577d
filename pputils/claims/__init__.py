"""The thesis' claims, measured: :mod:`~pputils.figures.measures` and the :mod:`~pputils.claims.ledger`.

Book production side (it uses the run functions of :mod:`pputils.figures`). In a notebook,
``claims.show(3)`` displays the verdicts of chapter 3 as an HTML table (with a plain-text
version for nbval and terminals); ``claims.show()`` lists all of them.
"""
from __future__ import annotations

import html
import types
from collections import Counter

import numpy as np

from ..figures import measures
from .ledger import (CLAIMS, FAILS, HOLDS, QUALIFIED, VERDICTS, Claim, Verdict, claims_of, coord_settling, evaluate,
                     evaluate_all, ttg, turtle_path_gap, turtle_ttg)

__all__ = ["measures", "CLAIMS", "Claim", "Verdict", "evaluate", "evaluate_all", "claims_of", "show", "ClaimsTable",
           "HOLDS", "FAILS", "QUALIFIED", "VERDICTS", "counts", "fmt", "glue", "glue_saved", "glued", "coord_settling", "ttg", "turtle_path_gap", "turtle_ttg"]

_LABEL = {HOLDS: "holds", QUALIFIED: "holds with a qualification", FAILS: "fails"}
#: verdict colours for a light page, at least 4.5:1 on white and on the theme's striped rows (#f3f4f5);
#: the site's dark mode sets its own per class (_static/pp-dark-mode.css)
_STYLE = {HOLDS: "color:#1a7f37", QUALIFIED: "color:#8a5a00", FAILS: "color:#cf222e"}


def counts(verdicts: list[Verdict]) -> dict:
    """Number of claims per verdict, in the order holds, qualified, fails."""
    c = Counter(v.verdict for v in verdicts)
    return {k: c.get(k, 0) for k in VERDICTS}


class ClaimsTable:
    """A list of verdicts that displays as an HTML table (``_repr_html_``) and as plain text (``repr``).

    ``full=True`` adds the measurement and the criterion of each claim (the appendix).
    """

    def __init__(self, verdicts: list[Verdict], full: bool = False):
        self.verdicts = list(verdicts)
        self.full = full

    def __len__(self) -> int:
        return len(self.verdicts)

    def counts(self) -> dict:
        return counts(self.verdicts)

    def _tally(self) -> str:
        c = self.counts()
        return (f"{len(self.verdicts)} claims: {c[HOLDS]} hold, {c[QUALIFIED]} hold with a qualification, "
                f"{c[FAILS]} fail")

    def __repr__(self) -> str:
        lines = [self._tally()]
        for v in self.verdicts:
            c = v.claim
            lines.append("")
            lines.append(f"[{v.verdict}] {c.id} ({c.subject}, {c.where}): \"{c.quote}\"")
            if self.full:
                lines.append(f"    measure: {c.measure}")
                lines.append(f"    criterion: {c.criterion}")
            lines.append(f"    measured: {v.numbers_text()}")
            if v.note:
                lines.append(f"    note: {v.note}")
        return "\n".join(lines)

    def _repr_pretty_(self, p, cycle) -> None:
        p.text(repr(self))

    def _repr_html_(self) -> str:
        e = html.escape
        head = ["claim", "thesis says", "measured", "verdict"]
        if self.full:
            head[2:2] = ["measure and criterion"]
        rows = []
        for v in self.verdicts:
            c = v.claim
            cells = [f"<code>{e(c.id)}</code><br>{e(c.subject)}",
                     f"&ldquo;{e(c.quote)}&rdquo; <small>({e(c.where)})</small>"]
            if self.full:
                cells.append(f"{e(c.measure)}<br><small><em>Criterion:</em> {e(c.criterion)}</small>")
            cells.append(e(v.numbers_text()))
            note = f"<br><small>{e(v.note)}</small>" if v.note else ""
            cells.append(f"<strong class=\"pp-{v.verdict}\" style=\"{_STYLE[v.verdict]}\">{e(_LABEL[v.verdict])}</strong>{note}")
            rows.append("<tr>" + "".join(f"<td>{x}</td>" for x in cells) + "</tr>")
        return ("<div class=\"pputils-claims\"><p>" + e(self._tally()) + "</p>\n<table class=\"table\">\n<thead><tr>"
                + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead>\n<tbody>\n" + "\n".join(rows)
                + "\n</tbody>\n</table></div>")


def show(chapter: int | None = None, full: bool = False, ids: list[str] | None = None,
         prefix: "str | tuple[str, ...] | None" = None) -> ClaimsTable:
    """Evaluate claims and return a displayable table.

    ``ids``: these claims; ``prefix``: the claims whose id starts with it (``"3.8"`` gives
    ``3.8/...``; a tuple of prefixes is allowed); otherwise those of ``chapter`` (all if None).
    """
    if ids is not None:
        return ClaimsTable([evaluate(i) for i in ids], full)
    if prefix is not None:
        prefixes = (prefix,) if isinstance(prefix, str) else tuple(prefix)
        chosen = [c for c in CLAIMS.values() if any(c.id.startswith(p + "/") for p in prefixes)]
        if not chosen:
            raise ValueError(f"no claim id starts with {prefixes}")
        return ClaimsTable([evaluate(c) for c in chosen], full)
    return ClaimsTable(evaluate_all(chapter), full)


def fmt(value, spec: str = ".3g") -> str:
    """A measured number as the prose prints it: ``format(value, spec)``; None as "none"."""
    if value is None:
        return "none"
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)) and not spec.endswith(("e", "f", "g", "%")):
        return format(int(value), spec)
    return format(float(value), spec)


class Glued(str):
    """A glued number's text; shown bare (no quotes) wherever the kernel displays it."""

    def __repr__(self) -> str:
        return str(self)


#: every text glued in this kernel by :func:`glue`, by name: the prose writes
#: ``{eval}`claims.glued.NAME` ``, which JupyterLab (jupyterlab-myst) evaluates in the kernel and
#: the book build reads from the notebook's glue outputs (:mod:`pputils.claims.inline`)
glued = types.SimpleNamespace()


def glue(**values) -> None:
    """Glue numbers for the prose of a notebook (myst-nb ``glue``), formatted first.

    Each value is a number (formatted with ``.3g``), a ``(number, spec)`` pair or a string.
    The text is also kept as ``glued.NAME`` (:data:`glued`). Without myst-nb (e.g. on Colab)
    only that. Returns None, so a cell ending with it shows no output.
    """
    try:
        from myst_nb import glue as _glue
    except ImportError:  # pragma: no cover - e.g. on Colab
        _glue = None
    for name, val in values.items():
        spec = ".3g"
        if isinstance(val, tuple):
            val, spec = val
        text = fmt(val, spec)
        setattr(glued, name, Glued(text))
        if _glue is not None:
            _glue(name, text, display=False)


def glue_saved(notebook: str, *names: str) -> None:
    """Glue again, for this notebook's prose, the texts that the book's ``notebook`` (e.g.
    ``"ch5_ros"``) glued under ``names``, as its saved outputs hold them (nbval checks those).

    A chapter quoting another's numbers writes ``{eval}`claims.glued.NAME` `` after this, which
    JupyterLab evaluates in its own kernel too; the notebook is found from the package (``book/``
    beside ``pputils/``), never from the current folder.

    Raises
    ------
    KeyError
        ``notebook`` glues no text under one of ``names``.
    """
    import json
    import os

    from .inline import glued_texts

    book = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "book")
    with open(os.path.join(book, notebook + ".ipynb"), encoding="utf-8") as f:
        texts = glued_texts(json.load(f))
    missing = [n for n in names if n not in texts]
    if missing:
        raise KeyError(f"{notebook}.ipynb glues no text named {', '.join(missing)}")
    glue(**{n: texts[n] for n in names})
