"""nbval on the book's notebooks, and the same comparison without a second execution.

``pytest --nbval book`` runs every notebook in a kernel and compares each cell's outputs with
the saved ones. ``pytest --nbval-saved-run _build/jupyter_execute book`` compares the saved
outputs with those of the run the book build has just made (``_build/jupyter_execute/book/*.ipynb``,
written by myst-nb), so that ``make test`` executes each notebook once. Both use nbval's own
collection and comparison: its cell markers (``# NBVAL_IGNORE_OUTPUT``, ``# NBVAL_SKIP``, ...)
and the equivalent cell tags (``nbval-ignore-output``, ``nbval-skip``, ...), its list of
outputs not compared (PNG, widget views, metadata), its stream merging.

When a cell's outputs differ, the report says which cell it is as Jupyter shows it and how
to refresh the saved outputs: nbval names a cell ``Cell N`` (N counts code cells from 0); a
student looks for the ``[n]`` that Jupyter prints beside it, or for the first line of its code.
"""
from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from nbval.plugin import IPyNbCell, IPyNbFile, coalesce_streams

ROOT = Path(__file__).resolve().parents[1]
_failed: list[str] = []


def pytest_addoption(parser):
    parser.getgroup("nbval").addoption(
        "--nbval-saved-run", metavar="DIR", default=None,
        help="compare each notebook's saved outputs with those of an executed copy under DIR "
             "(same path relative to pytest's rootdir, e.g. the book build's _build/jupyter_execute) "
             "instead of running it")


def _rel(path) -> Path:
    path = Path(str(path)).resolve()
    try:
        return path.relative_to(ROOT)
    except ValueError:
        return path


def pytest_configure(config):
    if config.getoption("nbval_saved_run") and (config.option.nbval or config.option.nbval_lax):
        raise pytest.UsageError("--nbval-saved-run compares without running: leave out --nbval")


def pytest_collect_file(file_path, parent):
    run = parent.config.getoption("nbval_saved_run")
    if run and file_path.suffix == ".ipynb":
        return SavedRunFile.from_parent(parent, path=file_path, run=Path(run))


class SavedRunFile(IPyNbFile):
    """A notebook whose cells are checked against an executed copy, with no kernel."""

    def __init__(self, *args, run: Path, **kwargs):
        super().__init__(*args, **kwargs)
        self.run_path = run / Path(str(self.fspath)).resolve().relative_to(self.config.rootpath)
        self.run_cells: list | None = None

    def setup(self):
        self.setup_sanitize_files()
        if not self.run_path.is_file():
            raise FileNotFoundError(f"{_rel(self.fspath)} has no executed copy {self.run_path}: "
                                    f"the book build did not run it")
        run = nbformat.read(str(self.run_path), as_version=4)
        self.run_cells = [c for c in run.cells if c.cell_type == "code"]
        # myst-nb moves glued values (`glue(name, value)`) out of the cells into <name>.glue.json
        glue = self.run_path.with_suffix(".glue.json")
        self.glued = json.loads(glue.read_text()) if glue.is_file() else {}
        saved = {_glue_name(o) for c in self.nb.cells if c.cell_type == "code" for o in c.get("outputs", [])}
        self.unsaved_glue = sorted(set(self.glued) - saved)

    def collect(self):
        for item in super().collect():
            yield SavedRunCell.from_parent(self, name=item.name, cell_num=item.cell_num, cell=item.cell,
                                           options=item.options)

    def teardown(self):
        pass


def _glue_name(output) -> str | None:
    return output.get("metadata", {}).get("scrapbook", {}).get("name")


class SavedRunCell(IPyNbCell):
    """nbval's checks of one cell (errors, unrun reference with outputs, outputs), on the executed copy."""

    def _run_outputs(self, cell) -> list:
        """The executed copy's outputs of this cell, with its glued values put back where the saved
        cell has them (myst-nb keeps them apart, by name); a name the run did not glue stays missing."""
        rest = iter(cell.outputs)
        outs = []
        for saved in self.cell.outputs:
            name = _glue_name(saved)
            if name is None:
                outs.extend(o for o in [next(rest, None)] if o is not None)
            elif name in self.parent.glued:
                g = self.parent.glued[name]
                prefix = g["metadata"]["scrapbook"].get("mime_prefix", "")
                outs.append(nbformat.from_dict({**g, "data": {prefix + k: v for k, v in g["data"].items()}}))
        return outs + list(rest)

    def runtest(self):
        if self.options["skip"]:
            pytest.skip()
        cells = self.parent.run_cells
        if self.cell_num >= len(cells) or cells[self.cell_num].source != self.cell.source:
            self.raise_cell_error(f"the executed copy {self.parent.run_path} has other code in this cell: "
                                  f"it was run from another version of the notebook")
        outs = coalesce_streams(self._run_outputs(cells[self.cell_num]))
        self.test_outputs = outs
        errors = [o for o in outs if o.output_type == "error"]
        if errors and not self.options["check_exception"]:
            self.raise_cell_error("Cell execution caused an exception", "\n".join(errors[0].traceback))
        unrun = self.cell.execution_count is None
        if unrun and self.cell.outputs:
            self.raise_cell_error("Unrun reference cell has outputs")
        if self.options["check"] and not unrun:
            if not self.compare_outputs(outs, coalesce_streams(self.cell.outputs)):
                self.raise_cell_error("Cell outputs differ", "\n".join(self.comparison_traceback))
        if self.cell_num == len(cells) - 1 and self.parent.unsaved_glue:
            self.raise_cell_error(f"the run glued values that no saved cell has: {', '.join(self.parent.unsaved_glue)}")


def describe(item) -> str:
    """One line locating the nbval item ``item`` for a reader of the notebook, and the fix."""
    cell = item.cell
    rel = _rel(item.fspath)
    shown = f"[{cell.execution_count}]" if cell.get("execution_count") else "[ ] (saved without a number)"
    first = next((ln for ln in cell.source.splitlines() if ln.strip() and not ln.startswith("#")), "").strip()
    return (f"{rel}: the cell shown as {shown} in Jupyter (nbval's {item.name}, cell id {cell.get('id', '?')}, "
            f"starting `{first[:60]}`) gives other outputs than the saved ones. If the change is intended, "
            f"refresh them with: make notebooks NB={rel}")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.when == "call" and report.failed and hasattr(item, "cell") and hasattr(item, "cell_num"):
        text = describe(item)
        _failed.append(text)
        report.sections.append(("which cell, and how to refresh it", text))


def pytest_terminal_summary(terminalreporter):
    if _failed:
        terminalreporter.section("notebook outputs differ from the saved ones")
        for text in _failed:
            terminalreporter.write_line(text)
