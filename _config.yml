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

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true

launch_buttons:
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  extra_extensions:
    - sphinx_exercise
  config:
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
