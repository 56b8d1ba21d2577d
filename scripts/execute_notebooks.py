"""Re-execute notebooks in place so that their saved outputs (which nbval checks) are current.

Usage (what ``make notebooks [NB=...]`` runs)::

    python scripts/execute_notebooks.py [NOTEBOOK ...]

A NOTEBOOK is a path (from the current folder or the project root) or a chapter name
(``ch3_polar``, ``ch3_polar.ipynb``); default: every notebook in ``book/``. Run it after
changing a cell, or after a change to pputils that alters a printed number, and commit the
notebooks it rewrites.

Idempotent: a notebook whose code and outputs did not change is not rewritten (not a byte).
Every source of run-to-run difference is removed where it arises:

* execution timestamps (cell metadata ``execution``) and saved widget state (notebook
  metadata ``widgets``) are not stored;
* consecutive stdout/stderr messages of a cell are merged (their split depends on timing);
* ipywidgets' model ids (random UUIDs, made by the kernel) are replaced by ids derived from
  the notebook's name and the order of appearance;
* the values of the prose's ``{eval}`` expressions are stored in their markdown cells
  (:func:`pputils.claims.inline.expression_results`), taken from the glue outputs;
* the kernel runs with a fixed hash seed (``PYTHONHASHSEED``) and ``SOURCE_DATE_EPOCH``
  (matplotlib's date in SVG/PDF metadata); PNG figures carry no date;
* matplotlib's JavaScript animations (``to_jshtml``) name their elements with a random
  UUID: the executor replaces it by a deterministic one;
* a cell that prints a wall-time measurement (tag ``wall-time``) keeps its saved output while
  its code is unchanged (``--timings`` measures again); the book build still runs it fresh.

The first code cell (tag ``pputils-install``) is rewritten from ``repository.url`` in
``_config.yml`` (see :mod:`pputils.launch`).
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from jupyter_client import KernelManager
from nbclient import NotebookClient

from pputils import launch
from pputils.claims import inline

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
_UUID = re.compile(r"\b[0-9a-f]{32}\b")
_ANIM_ID = re.compile(r"_anim_img([0-9a-f]{32})\b")
_UUID_DASHED = re.compile(r"\b[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\b")


def resolve(arg: str) -> Path:
    """A notebook given as a path (from the current folder or the root) or a name in book/."""
    for cand in (Path(arg), ROOT / arg, BOOK / arg, BOOK / f"{arg}.ipynb"):
        if cand.is_file() and cand.suffix == ".ipynb":
            return cand.resolve()
    known = ", ".join(p.stem for p in sorted(BOOK.glob("*.ipynb")))
    raise SystemExit(f"execute_notebooks: no notebook {arg!r}; give a path or one of: {known}")


def sync_install_cell(nb) -> bool:
    """Write the install cell for the repository of ``_config.yml``; True if it changed."""
    url, branch = launch.repository(ROOT / "_config.yml")
    source = launch.install_cell_source(url, branch)
    for cell in nb.cells:
        if cell.cell_type == "code" and launch.INSTALL_TAG in cell.metadata.get("tags", []):
            if cell.source != source:
                cell.source = source
                return True
            return False
    return False


def _stable_ids(nb, salt: str) -> None:
    """Replace random ids in outputs (widget model ids, animation element ids) by stable ones."""
    mapping: dict[str, str] = {}

    def stable(m: re.Match) -> str:
        old = m.group(0)
        if old not in mapping:
            digest = hashlib.sha1(f"{salt}:{len(mapping)}".encode()).hexdigest()[:32]
            if "-" in old:
                digest = f"{digest[:8]}-{digest[8:12]}-{digest[12:16]}-{digest[16:20]}-{digest[20:32]}"
            mapping[old] = digest
        return mapping[old]

    for cell in nb.cells:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            view = data.get("application/vnd.jupyter.widget-view+json")
            if view and "model_id" in view:
                view["model_id"] = _UUID.sub(stable, view["model_id"])
            html = data.get("text/html")
            if html:
                text = html if isinstance(html, str) else "".join(html)
                for anim_id in dict.fromkeys(_ANIM_ID.findall(text)):  # matplotlib's to_jshtml: uuid4().hex
                    text = text.replace(anim_id, stable(re.match(".*", anim_id)))
                data["text/html"] = text


def _coalesce_streams(cell) -> None:
    """Merge consecutive stdout (stderr) outputs: how a print is split into messages depends on
    the kernel's flush timing; Jupyter shows the merged text, and nbval compares it."""
    merged = []
    for out in cell.get("outputs", []):
        if (out.get("output_type") == "stream" and merged and merged[-1].get("output_type") == "stream"
                and merged[-1].get("name") == out.get("name")):
            merged[-1]["text"] += out["text"]
        else:
            merged.append(out)
    if "outputs" in cell:
        cell["outputs"] = merged


def canonical(nb, salt: str) -> None:
    """Drop what changes from run to run without changing what the notebook shows."""
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        _coalesce_streams(cell)
    _stable_ids(nb, salt)
    inline.expression_results(nb)  # the prose's numbers, shown by JupyterLab before any cell runs


WALL_TIME_TAG = "wall-time"


def execute(path: Path, timings: bool = False) -> tuple[float, bool]:
    """Run ``path`` in a fresh kernel; rewrite it only if a byte would change. (seconds, rewritten)."""
    before = path.read_text()
    nb = nbformat.reads(before, as_version=4)
    sync_install_cell(nb)
    kept = {} if timings else {c.id: (c.source, c.outputs) for c in nb.cells
                               if c.cell_type == "code" and WALL_TIME_TAG in c.metadata.get("tags", []) and c.outputs}
    start = time.perf_counter()
    env = {"PYTHONHASHSEED": "0", "SOURCE_DATE_EPOCH": "0"}
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)  # inherited by the kernel
    try:
        # IPC sockets, not TCP ports: several kernels started at once on a shared machine can
        # race for the same localhost port and hang
        with tempfile.TemporaryDirectory(prefix="pp-kernel-") as sockets:
            km = KernelManager(kernel_name="python3", transport="ipc", ip=str(Path(sockets) / "kernel"))
            try:
                NotebookClient(nb, km=km, timeout=900, resources={"metadata": {"path": str(path.parent)}}).execute()
            finally:
                if km.has_kernel:
                    km.shutdown_kernel(now=True)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for cell in nb.cells:
        if cell.get("id") in kept and kept[cell.id][0] == cell.source:
            cell.outputs = kept[cell.id][1]
    canonical(nb, path.stem)
    after = nbformat.writes(nb)
    after += "" if after.endswith("\n") else "\n"  # as nbformat.write does
    changed = after != before
    if changed:
        path.write_text(after)
    return time.perf_counter() - start, changed


def main(argv: list[str]) -> int:
    timings = "--timings" in argv
    paths = [resolve(a) for a in argv if a != "--timings"] or sorted(BOOK.glob("*.ipynb"))
    for p in paths:
        seconds, changed = execute(p, timings)
        print(f"{p.relative_to(ROOT)}: {seconds:.0f} s, {'rewritten' if changed else 'unchanged'}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
