# Jupyter Book 1.x configuration. The book's root is the repository's root; only the
# files listed in _toc.yml are built (README.md, tests/, .venv/ etc. stay out).
title: "hbrake — plug + regenerative braking of an EV, replicated"
author: hbrake contributors
copyright: "2015–2026 (thesis: A. A. Mahapatra; replication: hbrake contributors)"
logo: ""

only_build_toc_files: true
exclude_patterns:
  # hidden folders (.venv, .git, .pytest_cache, .hypothesis, .ci, ...) and tool output
  - ".*"
  - "**/.*"
  - "*.egg-info"
  - .venv
  - .venv/**
  - _build
  - _build/**
  - tests
  - tests/**
  - benchmarks
  - benchmarks/**
  - hbrake
  - hbrake/**
  - data
  - data/**
  - README.md
  - "**/.ipynb_checkpoints"

# Notebooks are committed WITH their outputs and are rendered as stored: the build never
# runs them. `make test` re-executes every notebook with nbval and compares the outputs,
# so a stale stored output fails the tests rather than silently changing the book.
execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence

bibtex_bibfiles:
  - book/references.bib

# No network on the build/test machines: no repository, launch or download-from-CDN features.
repository:
  url: ""
  branch: main
html:
  favicon: book/favicon.svg
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

sphinx:
  local_extensions:
    # Drops duplicated inline <script>s (Sphinx 7.4 bug); see the module's docstring.
    jb_fixes: book/_ext
  extra_extensions:
    # MathJax 3 (3.2.2) served from _static/mathjax instead of the default CDN.
    - sphinx-mathjax-offline
  config:
    # pydata-sphinx-theme logs a console error for an empty default mode.
    html_context:
      default_mode: auto
    # Copied to the site's root: /favicon.ico for pages without an icon link (index.html).
    html_extra_path:
      - book/_extra
    bibtex_reference_style: author_year
    bibtex_default_style: plain
