"""The release metadata: one version number (``pputils.__version__``) everywhere it appears.

pyproject.toml reads it (``dynamic = ["version"]``, setuptools ``attr``); the provenance
footers of figures and explorers import it; CITATION.cff and CHANGELOG.md repeat it as
text, so they are checked here. (The PDF's title page is checked by ``scripts/pdf.py
--check``, run by ``scripts/test.sh``.)
"""
from __future__ import annotations

import importlib.metadata
import re
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

import pputils  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VERSION = pputils.__version__


def test_version_is_pep440_release() -> None:
    assert re.fullmatch(r"\d+\.\d+\.\d+", VERSION), VERSION


def test_pyproject_reads_the_package_version() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"], "pyproject.toml must not repeat the version"
    assert project["project"]["dynamic"] == ["version"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "pputils.__version__"}


def test_installed_metadata_agrees() -> None:
    assert importlib.metadata.version("pputils") == VERSION


def test_version_written_once_in_the_package() -> None:
    """No module of pputils spells the version out: they all import ``__version__``."""
    hits = [str(p.relative_to(ROOT)) for p in (ROOT / "pputils").rglob("*.py")
            if p.name != "__init__.py" or p.parent.name != "pputils"
            if re.search(r"__version__\s*=|[\"']" + re.escape(VERSION) + r"[\"']", p.read_text())]
    assert not hits, f"version spelled out in {hits}"


def test_provenance_footers_carry_the_version() -> None:
    from pputils.figures import plotting, ros
    from pputils.interactive import explorer

    res = pputils.simulate("3.5", q0=(-1, -1, 0), t_final=0.5)
    assert plotting.provenance_text(res).startswith(f"pputils {VERSION} | law 3.5")
    fig = plt.figure()
    try:
        assert ros.provenance_ros(fig).pputils_provenance.startswith(f"pputils {VERSION} |")
    finally:
        plt.close(fig)

    def tiny(a: float = 1.0) -> plt.Figure:
        f, ax = plt.subplots(figsize=(1, 1))
        ax.plot([0, a])
        return plotting.provenance(f, note=f"a={a}")

    ex = explorer.build(tiny, {"a": [1.0, 2.0]})
    assert all(fr.provenance.startswith(f"pputils {VERSION} |") for fr in ex.frames.values())
    assert f"pputils {VERSION} | a=1" in ex.html()


def test_citation_cff() -> None:
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0"
    for key in ("message", "title", "authors", "version", "license"):
        assert cff.get(key), f"CITATION.cff: {key} missing"
    assert str(cff["version"]) == VERSION
    assert cff["license"] == "MIT"
    thesis = [r for r in cff.get("references", []) if r.get("type") == "thesis"]
    assert len(thesis) == 1, "CITATION.cff: the thesis must be a references: entry of type thesis"
    assert thesis[0]["authors"][0]["family-names"] == "Zambelli" and thesis[0]["year"] == 2013


def test_changelog_first_entry_is_this_version() -> None:
    """The first released entry is this version; changes since sit above it under "Unreleased"."""
    heads = re.findall(r"^## (\S+)", (ROOT / "CHANGELOG.md").read_text(), flags=re.M)
    released = heads[1:] if heads[:1] == ["Unreleased"] else heads
    assert released and released[0] == VERSION, f"first released CHANGELOG.md entry {released[:1]} is not {VERSION}"
    assert "Unreleased" not in released, "one Unreleased section, at the top"


def test_license_is_mit_everywhere() -> None:
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "pp-unicycle contributors" in text
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == {"text": "MIT"}
    assert "MIT" in (ROOT / "README.md").read_text().split("## License", 1)[1]
