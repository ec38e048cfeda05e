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
    # Attribute docstrings are prose, not napoleon's inline "type: text"; see its docstring.
    api_docs: book/_ext
    # A line at the end of every page: the hbrake version, git commit and lock-file hash
    # that executed the page's stored outputs (recorded by `make notebooks`).
    provenance: book/_ext
    # The references page labelled "Krause et al., 2002" like the citations (pybtex style
    # "authoryear", selected below).
    bib_style: book/_ext
  extra_extensions:
    # MathJax 3 (3.2.2) served from _static/mathjax instead of the default CDN.
    - sphinx-mathjax-offline
    # book/api.md: the API reference from the package's numpy-style docstrings.
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  config:
    # The book's figures are "Figure 1", "Figure 2", ... of each page, so that they are not
    # mistaken for the thesis's "Fig. 3.2" (the scheme is explained on book/ch2_models).
    numfig_format:
      figure: "Figure %s"
    # pydata-sphinx-theme logs a console error for an empty default mode.
    html_context:
      default_mode: auto
    # Copied to the site's root: /favicon.ico for pages without an icon link (index.html).
    html_extra_path:
      - book/_extra
    # book/_static/hbrake.css: the screen layout (a table cell wraps between words only, a
    # wide table scrolls in its own box, nothing scrolls the page sideways; on a phone a prose
    # table is one block per row, labelled by hbrake.js) and the print layout used by
    # `make pdf` and the browser's print.
    html_static_path:
      - book/_static
    html_css_files:
      - hbrake.css
    html_js_files:
      - hbrake.js
    bibtex_reference_style: author_year
    bibtex_default_style: authoryear
    # --- API reference (book/api.md) ---
    # no-value: a module constant or attribute is shown by its name, type and docstring,
    # never by its value (a dict's repr ran to a paragraph, and the plot labels in
    # hbrake.cli.PLOTS reached the page and the PDF as raw TeX); the value is in the source.
    autodoc_default_options:
      members: true
      undoc-members: true
      show-inheritance: true
      member-order: bysource
      no-value: true
    autodoc_typehints: signature
    autodoc_class_signature: separated
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
    # "float, optional", "{'a', 'b'}", "list of str": optional/default in italics, literals
    # as code, each type name a cross-reference.
    napoleon_preprocess_types: true
    # [text](target) links in the pages resolve to pages, labels and equations only: with
    # the API documented, a Python object of the same name (the module hbrake.assumptions,
    # the attribute Ledger.errata) would make [errata page](errata) ambiguous. Python
    # objects are linked with roles, e.g. {func}`hbrake.scenarios.run`.
    myst_ref_domains: ["std", "math"]
    # Under -n (nitpicky) every type in a signature or docstring must resolve. hbrake's own
    # types resolve to the API page. Types of other packages (NumPy, pandas, JAX, SciPy,
    # Matplotlib, SymPy, diffrax, ...) and of the standard library would need intersphinx,
    # which downloads their inventories: the build machines have no network, so these
    # references are not linked (shown as plain names) and not reported, by prefix below.
    # Anything else unresolved, e.g. a misspelt hbrake name, still fails the strict build.
    nitpick_ignore_regex:
      # third-party packages (their import names and usual aliases)
      - [ "py:.*", "(numpy|np|pandas|pd|scipy|matplotlib|mpl|plt|sympy|sp|dask|distributed|SALib|pyarrow|nbformat|IPython|casadi|pybammsolvers)(\\..*)?" ]
      # the standard library (no inventory without network either)
      - [ "py:.*", "(collections|pathlib|types|typing|argparse|dataclasses|enum|functools|os|io|json|tomllib|numbers|_thread)(\\..*)?" ]
      # numpydoc's generic type words ("mapping of str to float", "sequence of (x, y)"),
      # which name no class
      - [ "py:class", "(mapping|sequence|iterable|callable|array_like|array-like|scalar|matrix|expression|expressions)" ]
