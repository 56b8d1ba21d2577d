"""Sphinx extension of the book build: the prose's computed numbers, ``{eval}`claims.glued.NAME` ``.

One spelling for both readers of a notebook. In JupyterLab, jupyterlab-myst evaluates the
expression in the kernel (:data:`pputils.claims.glued`, filled by :func:`pputils.claims.glue`).
On the site this role replaces myst-nb's ``eval`` (which needs a live kernel in the build) and
pastes the text glued under ``NAME`` in the same notebook, from its outputs, as
``{glue:text}`NAME` `` does: it works on executed and on committed outputs alike, and nbval
checks those outputs. Any other expression is a build warning (an error with ``-W``).
"""
from __future__ import annotations

import re

#: the only expression the book's prose evaluates
EXPRESSION = re.compile(r"claims\.glued\.([A-Za-z_]\w*)")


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
    return {"parallel_read_safe": True, "parallel_write_safe": True}
