# Jupyter Book 1 configuration (https://jupyterbook.org/en/stable/customize/config.html)
title: "pp-unicycle: posture regulation of unicycle robots with prescribed performance"
author: pp-unicycle contributors
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, _assets, .cache, .venv, "**.ipynb_checkpoints", "**/node_modules", tests, pputils]

execute:
  execute_notebooks: force   # always run notebooks fresh, so the build checks the code
  timeout: 600
  allow_errors: false
  raise_on_error: true       # a failing cell fails the build

parse:
  myst_enable_extensions: [amsmath, colon_fence, dollarmath, linkify, substitution]

bibtex_bibfiles:
  - book/references.bib

# The project's public repository: the one setting for launch buttons and install cells.
# Empty (no public repository yet): no Binder/Colab buttons, and the notebooks' install cell
# names no URL (it points at the README's `make lab` / `pip install -e .`). When there is one,
# set url (https://github.com/OWNER/NAME) and branch, then run `make notebooks` so the install
# cells pip-install from it; pputils.launch (below) shows the buttons only when url is set.
repository:
  url: ""
  branch: main
  path_to_book: ""

# the PDF is printed from the single-page HTML (scripts/pdf.py), not built with LaTeX: without
# jupyter-book's LaTeX extension (which does not declare itself parallel-safe) the book builds on 2 processes
latex:
  use_jupyterbook_latex: false

html:
  favicon: book/favicon.svg   # without one, browsers request /favicon.ico (a 404 in the browser suite)
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true

# Rocket menu of each notebook page, only when repository.url is set: open it on Binder or
# Colab (the page's first cell then installs pputils there). The download menu offers the .ipynb.
launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com
  thebe: false

sphinx:
  extra_extensions:
    - sphinx_exercise
    - sphinx.ext.autodoc    # the API page (book/api.ipynb), from the docstrings
    - sphinx.ext.napoleon   # numpy-style docstrings
    - pputils.interactive.explorer   # sets PPUTILS_STATIC=1: explore() renders kernel-free explorers, no widgets
    - pputils.launch                 # no launch buttons unless repository.url is set
    - pputils.claims.inline          # {eval}`claims.glued.NAME`: the glued number, on the site as in JupyterLab
    - pputils.interactive.access     # text alternatives from the captions, controls named by their text
  config:
    # API page: numpy docstrings; types are documented in the Parameters sections, not the
    # signatures (no intersphinx offline, so numpy.ndarray in a signature could not resolve)
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_param: false
    napoleon_use_rtype: false
    autodoc_typehints: none
    autodoc_member_order: bysource
    # -n (nitpicky) on the API page: the plain-language types of numpy docstrings
    # (ndarray, callable, {"heating", "oscillator"}, (N, 3)) and the standard library (no
    # intersphinx offline) are not cross-reference targets
    nitpick_ignore_regex:
      - [py:class, 'ndarray|array_like|callable|mapping|sequence|optional|shape|N|n|\d+|\d+ (float|real numbers)|(dict|mapping) of .*|.* to (float|real number)']
      - [py:class, '\{?"[^"]*"\}?']
      - [py:mod, '(math|numbers|json|argparse)(\..+)?']
      - [py:class, '(math|numbers|json|argparse)(\..+)?']
      - [py:func, '(math|numbers|json|argparse)(\..+)?']
      - [py:exc, '(math|numbers|json|argparse)(\..+)?']
    # pydata-sphinx-theme 0.17 takes its default colour mode only from html_context; left
    # unset, its page script starts in mode "" and logs "Got invalid theme mode". "auto"
    # follows the reader's system setting; the header button switches auto/dark/light.
    html_context: {default_mode: auto}
    # one search control: the header's button (on every width), not also a field in the sidebar
    html_sidebars: {"**": [navbar-logo.html, icon-links.html, sbt-sidebar-nav.html]}
    bibtex_reference_style: author_year
    numfig: true
    numfig_secnum_depth: 1   # "Figure 3.10": numbered per chapter (needs numbered: true in _toc.yml)
    numfig_format: {figure: "Figure %s", table: "Table %s", code-block: "Listing %s", section: "Section %s"}
    # Offline pages: scripts/vendor-assets.sh fills _assets/vendor/, copied to
    # _build/html/vendor/. Relative paths here are relative to _build/html/_static/.
    html_extra_path: [_assets]
    mathjax_path: ../vendor/mathjax/es5/tex-mml-chtml.js
    nb_ipywidgets_js:
      ../vendor/requirejs/require.js: {}
      ../vendor/widgets-shim.js: {}
      ../vendor/html-manager/dist/embed-amd.js: {}
