"""Tables that are text and HTML at once.

:class:`Table` is a ``str`` (the fixed-width text of :func:`pputils.figures.plotting.table`,
so ``print`` and string tests keep working) that also knows its rows: displayed as the last
expression of a notebook cell it renders as a real HTML table on the site (``_repr_html_``),
with the same text as ``text/plain`` for nbval and terminals.
"""
from __future__ import annotations

import html

from ..registry import LAWS, FromStart

__all__ = ["Table", "parameter_table"]


class Table(str):
    """Fixed-width text table with an HTML rendering; build it with :meth:`from_rows`."""

    rows: list
    columns: list

    @classmethod
    def from_rows(cls, rows: list[dict], columns: list[str], caption: str | None = None) -> "Table":
        cells = [[str(r.get(c, "")) for c in columns] for r in rows]
        widths = [max(len(c), *(len(row[i]) for row in cells)) if cells else len(c) for i, c in enumerate(columns)]
        out = ["  ".join(c.ljust(w) for c, w in zip(columns, widths)), "  ".join("-" * w for w in widths)]
        out += ["  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
        text = "\n".join(out)
        if caption:
            text = caption + "\n" + text
        obj = cls(text)
        obj.rows, obj.columns, obj.caption = cells, list(columns), caption
        return obj

    def __repr__(self) -> str:
        return str(self)

    def _repr_pretty_(self, p, cycle) -> None:
        p.text(str(self))

    def _repr_html_(self) -> str:
        e = html.escape
        cap = f"<caption>{e(self.caption)}</caption>" if getattr(self, "caption", None) else ""
        head = "".join(f"<th>{e(c)}</th>" for c in self.columns)
        body = "\n".join("<tr>" + "".join(f"<td>{e(v)}</td>" for v in row) + "</tr>" for row in self.rows)
        return (f"<table class=\"table pputils-table\">{cap}\n<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n"
                "</tbody>\n</table>")

def parameter_table(fmt: str = "markdown") -> str:
    """Every law's default parameters, one row per (law, reference); "from q0" for a default of the start.

    Examples
    --------
    >>> from pputils.figures.tables import parameter_table
    >>> print(parameter_table().splitlines()[0])
    | law | what it does | reference | parameters (defaults) |
    """
    if fmt not in ("markdown", "html"):
        raise ValueError(f"fmt must be 'markdown' or 'html', got {fmt!r}")
    head = ("law", "what it does", "reference", "parameters (defaults)")
    rows = []
    for key, law in LAWS.items():
        for reference, defaults in law.defaults.items():
            cells = [(n, ("from q0" if type(v) is FromStart else repr(v)) if callable(v) else f"{float(v):.6g}")
                     for n, v in defaults.items()]
            rows.append((key, law.title, reference, cells))
    if fmt == "markdown":
        lines = ["| " + " | ".join(head) + " |", "|---|---|---|---|"]
        lines += [f"| {k} | {t} | {r} | " + ", ".join(f"`{n}` = {v}" for n, v in c) + " |" for k, t, r, c in rows]
        return "\n".join(lines)
    esc = html.escape
    lines = ['<table class="table pputils-parameters">', "<thead><tr>" + "".join(f"<th>{h}</th>" for h in head)
             + "</tr></thead>", "<tbody>"]
    for k, t, r, c in rows:
        params = ", ".join(f"<code>{esc(n)}</code> = {esc(v)}" for n, v in c)
        lines.append(f"<tr><td>{esc(k)}</td><td>{esc(t)}</td><td>{esc(r)}</td><td>{params}</td></tr>")
    return "\n".join([*lines, "</tbody>", "</table>"])
