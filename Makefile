# pp-unicycle: build and test. `make test` is what CI runs (.ci/run).
# Every recipe uses absolute paths under ROOT (the folder of this Makefile), so each target
# works from any folder: `make -C path/to/pp-unicycle lab` or `make -f path/to/Makefile lab`.
ROOT := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
VENV := $(ROOT)/.venv
BIN  := $(VENV)/bin
# `make notebooks NB=book/ch3_polar.ipynb` (or NB=ch3_polar): only those; default every notebook
NB ?=
# extra JupyterLab options, e.g. `make lab LAB_ARGS="--no-browser --port 8890"`
LAB_ARGS ?=

.PHONY: venv assets book pdf browser test test-fast bench notebooks lab claims-data clean distclean

venv: $(VENV)/.stamp

# (Re)install when requirements.txt or pyproject.toml change. uv installs the same pinned set as
# pip in seconds, not minutes (measured on a fresh venv: 8 s against 169 s; identical `pip freeze`).
# Bytecode is compiled at install (pip does it, uv only when asked): where PYTHONDONTWRITEBYTECODE is
# set, as on this CI machine, every process would otherwise compile numpy, scipy, matplotlib, IPython
# ... from source, each kernel and each test subprocess again (importing the stack: 6.4 CPU-s, 2.0
# with bytecode; the unit tests: 389 CPU-s, 311 with it). Compiling costs about 36 CPU-s once.
UV := uv==0.13.15
$(VENV)/.stamp: $(ROOT)/requirements.txt $(ROOT)/pyproject.toml
	test -x $(BIN)/python || python3 -m venv $(VENV)
	test -x $(BIN)/uv || $(BIN)/pip install --disable-pip-version-check -q $(UV)
	$(BIN)/uv pip install -q --compile-bytecode --python $(BIN)/python -r $(ROOT)/requirements.txt
	$(BIN)/uv pip install -q --python $(BIN)/python -e $(ROOT)
	$(BIN)/python -m compileall -q $(ROOT)/pputils
	touch $@

# Offline copies of MathJax, require.js and the ipywidgets html-manager (npm).
assets:
	bash $(ROOT)/scripts/vendor-assets.sh

# The HTML book in _build/html; any Sphinx warning fails the build. scripts/build.py is
# `jupyter-book build` reading (executing) two notebooks at a time, the slowest first.
book: venv assets
	cd $(ROOT) && $(BIN)/python scripts/build.py . --all -W -n --keep-going

# The whole book as one PDF, _build/pdf/book.pdf (copied to _build/html/pp-unicycle.pdf, which
# the front page links): the single-page HTML printed by chromium (scripts/pdf.py). After
# `make book` the single page reuses its executed notebooks (no second execution).
pdf: venv assets
	cd $(ROOT) && $(BIN)/jupyter-book build . --builder singlehtml -W -n --keep-going
	cd $(ROOT) && $(BIN)/python scripts/pdf.py

# The browser suite against the built site (tests/browser; screenshots in _build/screenshots).
browser: venv
	bash $(ROOT)/scripts/browser.sh

# Book build (executes every notebook once), saved notebook outputs compared with that run
# (nbval), PDF, browser suite, and beside the last three the unit tests and doctests; a table of
# stage times at the end. The environment and the npm assets are installed side by side first.
test:
	$(MAKE) --no-print-directory -f $(ROOT)/Makefile -j2 venv assets
	bash $(ROOT)/scripts/test.sh

# The edit-run loop: unit tests and doctests only, on 2 processes (a few minutes).
test-fast: venv
	bash $(ROOT)/scripts/test.sh fast

# Benchmarks (not part of the tests): prints the table, writes book/data/bench.{json,md}.
bench: venv
	cd $(ROOT) && $(BIN)/python -m bench.run

# Re-run notebooks in place (after a change to a cell or to pputils that alters an output);
# nbval compares the saved outputs. Idempotent: an unchanged notebook keeps every byte.
notebooks: venv
	cd $(ROOT) && $(BIN)/python scripts/execute_notebooks.py $(NB)

# JupyterLab on the book's notebooks, with pputils importable, the widgets live and the MyST
# rendered (jupyterlab-myst); no news prompt, the notebook's kernel started without asking
# (scripts/lab-overrides.json). `make lab NB=ch3_polar` opens that chapter.
lab: venv
	install -D -m 644 $(ROOT)/scripts/lab-overrides.json $(VENV)/share/jupyter/lab/settings/overrides.json
	cd $(ROOT)/book && $(BIN)/jupyter lab --ServerApp.root_dir=$(ROOT)/book $(if $(filter 0,$(shell id -u)),--allow-root) $(LAB_ARGS) $(if $(NB),$(basename $(notdir $(NB))).ipynb)

# Re-run the settings searches of the claims ledger (about 40 s): writes book/data/settings_search.json.
claims-data: venv
	cd $(ROOT) && $(BIN)/python -m pputils.claims.search

clean:
	rm -rf $(ROOT)/_build $(ROOT)/_assets $(ROOT)/.pytest_cache $(ROOT)/.hypothesis
	find $(ROOT) -name __pycache__ -not -path '$(VENV)/*' -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) $(ROOT)/.cache
