"""Sphinx extension of the book build: the prose's computed numbers, ``{eval}`claims.glued.NAME` ``.

One spelling for both readers of a notebook. In JupyterLab, jupyterlab-myst evaluates the
expression in the kernel (:data:`pputils.claims.glued`, filled by :func:`pputils.claims.glue`).
On the site this role replaces myst-nb's ``eval`` (which needs a live kernel in the build) and
pastes the text glued under ``NAME`` in the same notebook, from its outputs, as
``{glue:text}`NAME` `` does: it works on executed and on committed outputs alike, and nbval
checks those outputs. Any other expression is a build warning (an error with ``-W``).

JupyterLab shows the numbers before any cell runs too: :func:`expression_results` stores each
markdown cell's values in its metadata (``user_expressions``, where jupyterlab-myst keeps what
the kernel answered), from the same glue outputs; the executor of the notebooks writes them.

Figure references are written ``[Figure 3.1](#fig-3-1)``, the number in the link text, because
jupyterlab-myst cannot number a figure that a code cell draws (it numbers only targets of the
markdown cells) and shows a ``{numref}`` to it as the bare label. Sphinx resolves the link to
the figure; :class:`FigureLinks` checks that its text says the number Sphinx gives that figure
(a build warning otherwise, an error with ``-W``), so the prose cannot go stale.
"""
from __future__ import annotations

import ast
import re

#: the only expression the book's prose evaluates
EXPRESSION = re.compile(r"claims\.glued\.([A-Za-z_]\w*)")
#: an inline expression of the prose
ROLE = re.compile(r"\{eval\}`([^`]*)`")
GLUE_MIME = "application/papermill.record/text/plain"


def _text(value) -> str:   # a notebook's text, as nbformat reads it (str) or as stored (list of lines)
    return "".join(value) if isinstance(value, list) else value


def glued_texts(nb) -> dict:
    """``{name: text}`` of the glue outputs of notebook ``nb`` (a dict as nbformat reads it)."""
    out = {}
    for cell in nb["cells"]:
        for o in cell.get("outputs", []) if cell["cell_type"] == "code" else []:
            name = o.get("metadata", {}).get("scrapbook", {}).get("name")
            if name is not None and GLUE_MIME in o.get("data", {}):
                out[name] = ast.literal_eval(_text(o["data"][GLUE_MIME]))
    return out


def expression_results(nb) -> None:
    """Store in each markdown cell of ``nb`` the values of its ``{eval}`` expressions, as jupyterlab-myst
    does after running the cell (``metadata.user_expressions``), from the notebook's glue outputs.

    Raises
    ------
    KeyError
        The prose quotes a name that no cell of the notebook glues.
    """
    texts = glued_texts(nb)
    for cell in nb["cells"]:
        found = ROLE.findall(_text(cell["source"])) if cell["cell_type"] == "markdown" else []
        if not found:
            cell["metadata"].pop("user_expressions", None)
            continue
        results = []
        for expr in found:
            match = EXPRESSION.fullmatch(expr.strip())
            if match is None or match.group(1) not in texts:
                raise KeyError(f"{{eval}}`{expr}`: no cell of the notebook glues {expr.strip()!r}")
            results.append({"expression": expr, "result": {"status": "ok", "data": {"text/plain": texts[match.group(1)]},
                                                           "metadata": {}}})
        cell["metadata"]["user_expressions"] = results


def _figure_links():
    from docutils import nodes
    from sphinx import addnodes
    from sphinx.transforms.post_transforms import SphinxPostTransform
    from sphinx.util import logging

    class FigureLinks(SphinxPostTransform):
        """``[Figure 3.1](#fig-3-1)``: a link to a numbered figure says the number Sphinx gives it."""

        default_priority = 5   # before myst-parser resolves the link (9) and drops its target

        def run(self, **kwargs) -> None:
            std = self.env.get_domain("std")
            fmt = self.config.numfig_format["figure"]
            for node in self.document.findall(lambda n: isinstance(n, (addnodes.pending_xref, nodes.reference))):
                if isinstance(node, nodes.reference):   # to a target of the same page (myst-parser resolved it)
                    if not node.get("id_link") or "refid" not in node:
                        continue
                    label, docname, target = node["refid"], self.env.docname, self.document.ids.get(node["refid"])
                else:
                    label = node.get("reftarget", "")
                    docname, labelid, _ = std.labels.get(label, ("", "", ""))
                    if node.get("reftype") != "myst" or not docname:
                        continue
                    target = self.env.get_doctree(docname).ids.get(labelid)
                if target is None or std.get_enumerable_node_type(target) != "figure":
                    continue
                try:
                    number = fmt % ".".join(map(str, std.get_fignumber(self.env, self.app.builder, "figure",
                                                                       docname, target)))
                except ValueError:   # a figure without a number (in an unnumbered page)
                    continue
                if node.astext() != number:
                    logging.getLogger(__name__).warning(
                        f"the link to {label} reads {node.astext()!r}: write [{number}](#{label})",
                        location=node, type="pputils", subtype="figure-link")

    return FigureLinks


def setup(app) -> dict:
    from myst_nb.core.variables import create_warning
    from myst_nb.ext.glue.roles import PasteTextRole

    class GluedText(PasteTextRole):
        def run(self):
            match = EXPRESSION.fullmatch(self.text.strip())
            if match is None:
                msg = f"{{eval}}`{self.text}`: the book evaluates only claims.glued.NAME"
                return [], [create_warning(msg, self.document, self.line, subtype="eval")]
            self.text = match.group(1)
            return super().run()

    app.add_role("eval", GluedText(), override=True)
    app.add_post_transform(_figure_links())
    return {"parallel_read_safe": True, "parallel_write_safe": True}
