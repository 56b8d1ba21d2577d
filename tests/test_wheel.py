"""The release artefacts: ``python -m build`` makes an sdist and, from it, a wheel; the wheel
installs alone in a clean venv (uv, as ``make venv``) and works there, away from the checkout.

The checkout is on no path of that venv's Python (``-I``: no PYTHONPATH, no current folder;
the current folder is a temporary one). The core needs numpy and scipy only; the ``book``
extra adds what the figures need. Nothing tested here reads the book's data (``pputils.data``
finds ``book/data`` only in a checkout).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

import pputils

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
#: folders of a checkout that are build outputs, caches or environments: never in the sdist
OUTPUTS = {"_build", "_assets", ".venv", ".cache", "node_modules", "__pycache__", ".pytest_cache", ".hypothesis",
           ".ipynb_checkpoints", "dist", ".git"}

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    # from a copy of the checkout: setuptools writes pputils.egg-info and build/ into the tree it builds,
    # which other tests running beside this one read
    src = tmp_path_factory.mktemp("src") / "pp-unicycle"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(*OUTPUTS, "build", "*.egg-info"))
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}   # build's --installer uv
    proc = subprocess.run([sys.executable, "-m", "build", "--installer", "uv", "--outdir", str(out), str(src)],
                          capture_output=True, text=True, env=env, cwd=out)
    assert proc.returncode == 0, f"python -m build failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return out


def test_sdist_holds_the_sources_and_no_build_output(dist: Path) -> None:
    (sdist,) = dist.glob("pputils-*.tar.gz")
    with tarfile.open(sdist) as tar:
        names = [n.split("/", 1)[1] for n in tar.getnames() if "/" in n]
    assert {"pyproject.toml", "README.md", "LICENSE", "pputils/__init__.py", "pputils/cli.py"} <= set(names)
    py = {str(p.relative_to(ROOT)) for p in (ROOT / "pputils").rglob("*.py") if "__pycache__" not in p.parts}
    assert py <= set(names), f"package modules missing from the sdist: {sorted(py - set(names))[:5]}"
    outputs = [n for n in names if OUTPUTS & set(n.split("/")) or n.endswith((".pyc", ".whl"))]
    assert not outputs, f"build outputs in the sdist: {outputs[:5]}"


def _run(python: Path, *args: str, cwd: Path) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(python), "-I", *args], check=True, capture_output=True, text=True, cwd=cwd,
                          env=env).stdout


def test_wheel_installs_alone_and_works(dist: Path, tmp_path: Path) -> None:
    (wheel,) = dist.glob("pputils-*.whl")
    venv, uv = tmp_path / "venv", BIN / "uv"
    subprocess.run([str(uv), "venv", "-q", "--python", sys.executable, str(venv)], check=True, cwd=tmp_path)
    python = venv / "bin" / "python"
    subprocess.run([str(uv), "pip", "install", "-q", "--python", str(python), str(wheel)], check=True, cwd=tmp_path)

    where = _run(python, "-c", "import pputils, importlib.util; print(pputils.__version__, pputils.__file__, "
                 "importlib.util.find_spec('matplotlib') is None)", cwd=tmp_path).split()
    assert where[0] == pputils.__version__ and Path(where[1]).is_relative_to(venv), where
    assert where[2] == "True", "the core pulled in matplotlib"
    simulate = ("-m", "pputils", "simulate", "3.16", "--q0", "-1", "-1", "0")
    summary = _run(python, *simulate, cwd=tmp_path)
    assert json.loads(summary)["law"] == "3.16"
    assert summary == _run(Path(sys.executable), *simulate, cwd=tmp_path), "the wheel simulates otherwise than the checkout"

    subprocess.run([str(uv), "pip", "install", "-q", "--python", str(python), f"{wheel}[book]"], check=True,
                   cwd=tmp_path)
    written = json.loads(_run(python, "-m", "pputils", "figures", "--out", str(tmp_path / "figs"), "--only", "2.1",
                              cwd=tmp_path))["written"]
    png = tmp_path / "figs" / "fig_2_1.png"
    assert written == [str(png)] and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
