"""Figure references of the prose, ``[Figure 3.1](#fig-3-1)`` (:mod:`pputils.claims.inline`): the
link text is what JupyterLab shows, so the book build checks it against the number Sphinx gives."""
from __future__ import annotations

import subprocess
import sys

WRONG = ["Figure 1.1", "fig-b", "Fig. 1.2"]


def test_a_figure_link_must_say_the_number_sphinx_gives(tmp_path):
    (tmp_path / "conf.py").write_text('extensions = ["myst_parser", "pputils.claims.inline"]\nnumfig = True\nnumfig_format = {"figure": "Figure %s"}\n')
    (tmp_path / "index.md").write_text("# Book\n\n```{toctree}\n:numbered:\none\ntwo\n```\n")
    (tmp_path / "a.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"/>')
    (tmp_path / "one.md").write_text("# One\n\n```{figure} a.svg\n:name: fig-a\n\nA caption.\n```\n\n"
                                     "```{figure} a.svg\n:name: fig-b\n\nAnother.\n```\n\nSee [Figure 1.2](#fig-b), not [Figure 1.2](#fig-a).\n")
    (tmp_path / "two.md").write_text("# Two\n\n" + "".join(f"See [{t}](#fig-b).\n\n" for t in ["Figure 1.2", *WRONG]))
    out = subprocess.run([sys.executable, "-m", "sphinx", "-q", "-b", "html", str(tmp_path), str(tmp_path / "_build")],
                         capture_output=True, text=True, check=True).stderr
    found = [line for line in out.splitlines() if "WARNING" in line]
    assert len(found) == 1 + len(WRONG), out
    # on the figure's own page (myst-parser resolves those links itself)
    assert "one.md:" in found[0] and "the link to fig-a reads 'Figure 1.2': write [Figure 1.1](#fig-a)" in found[0], found[0]
    found = found[1:]
    for text, line in zip(WRONG, found):
        assert f"two.md:{3 + 2 * (WRONG.index(text) + 1)}" in line, line
        assert f"the link to fig-b reads {text!r}: write [Figure 1.2](#fig-b)" in line, line
