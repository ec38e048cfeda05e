# hbrake — build, test and benchmark entry points (GNU make).
#
#   make book        strict Jupyter Book build into _build/html
#   make pdf         the whole book as one PDF, _build/pdf/hbrake.pdf (single-page build printed by Chromium)
#   make lint        ruff check (package, tests, benchmarks, book/_ext, notebooks), ruff format --check, mypy
#   make test        lint, unit tests, nbval over book/ notebooks, strict book build, browser check
#   make benchmark   benchmarks/run.py (when present)
#   make clean       remove _build
#
# Everything runs from the project's own virtualenv ($(VENV)), created from requirements.lock.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON3 ?= python3
CHROMIUM ?= /usr/bin/chromium
CHROMEDRIVER ?= /usr/bin/chromedriver
RUFF := $(VENV)/bin/ruff
MYPY := $(VENV)/bin/mypy

JB_BUILD = $(VENV)/bin/jupyter-book build . -W -n --keep-going
# Python sources under the lint gate; the notebooks are linted too, but not formatted.
LINT_PY = hbrake tests benchmarks book/_ext
NOTEBOOKS = $(shell find book -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' -not -path '*/_build/*' 2>/dev/null | sort)

.PHONY: help venv system-deps book pdf lint test benchmark clean notebooks

help:
	@echo "targets: book pdf lint test notebooks benchmark clean venv system-deps"

venv: $(VENV)/.installed

# The stamp is rebuilt whenever the lock or the project metadata changes.
$(VENV)/.installed: requirements.lock pyproject.toml
	$(PYTHON3) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	touch $@

# Debian's Chromium + ChromeDriver for tests/integration/test_book_browser.py (never a downloaded browser).
system-deps:
	@if [ -x $(CHROMIUM) ] && [ -x $(CHROMEDRIVER) ]; then \
	  echo "system-deps: $(CHROMIUM) and $(CHROMEDRIVER) present"; \
	else \
	  SUDO=; if [ "$$(id -u)" -ne 0 ]; then SUDO=sudo; fi; \
	  $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get update; \
	  $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y chromium chromium-driver; \
	fi

book: $(VENV)/.installed
	$(JB_BUILD)

# One PDF of the whole book: the strict single-page build, printed on A4 by Debian's headless
# Chromium once MathJax has typeset it (book/_ext/print_pdf.py; layout: book/_static/hbrake.css).
pdf: $(VENV)/.installed system-deps
	$(VENV)/bin/jupyter-book build . --builder singlehtml -W -n --keep-going
	$(PY) book/_ext/print_pdf.py _build/singlehtml _build/pdf/hbrake.pdf

# Rules, ignores and line length: pyproject.toml [tool.ruff*] and [tool.mypy]. All three checks
# run and report before the target fails.
lint: $(VENV)/.installed
	@rc=0; start=$$(date +%s); \
	$(RUFF) check $(LINT_PY) $(NOTEBOOKS) || rc=1; \
	$(RUFF) format --check $(LINT_PY) || rc=1; \
	$(MYPY) hbrake || rc=1; \
	echo "lint: ruff check, ruff format --check and mypy in $$(( $$(date +%s) - start )) s"; \
	exit $$rc

test: $(VENV)/.installed system-deps
	@echo "== [0/4] lint and types (make lint)"
	@$(MAKE) --no-print-directory lint
	@echo "== [1/4] unit tests (pytest -m 'not browser' tests/)"
	@rc=0; $(PY) -m pytest -m "not browser" tests/ || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "unit tests: none collected yet"; \
	elif [ $$rc -ne 0 ]; then exit $$rc; fi
	@echo "== [2/4] nbval: re-execute every notebook in book/"
	@if [ -z "$(NOTEBOOKS)" ]; then \
	  echo "nbval: no notebooks in book/ yet - skipping"; \
	else \
	  start=$$(date +%s); \
	  $(PY) -m pytest --nbval --nbval-current-env --nbval-sanitize-with book/sanitize.cfg \
	    -p no:cacheprovider book/; \
	  echo "nbval: executed $(words $(NOTEBOOKS)) notebook(s) in $$(( $$(date +%s) - start )) s"; \
	fi
	@echo "== [3/4] strict book build, and the PDF"
	$(JB_BUILD)
	@$(MAKE) --no-print-directory pdf
	@echo "== [4/4] browser check of _build/html, and of the PDF"
	$(PY) -m pytest -m browser -p no:cacheprovider tests/integration/test_book_browser.py \
	  tests/integration/test_pdf.py

# Re-execute every notebook in place (after a model change), then drop the per-cell
# execution timestamps and merge split stream outputs so that the stored notebooks stay
# deterministic, and record in each notebook's metadata the hbrake version, git commit
# (-dirty if tracked files differ from it) and requirements.lock hash that executed it.
# The record is taken before executing: the execution itself rewrites the notebooks.
notebooks: $(VENV)/.installed
	@prov=$$(mktemp); trap 'rm -f "$$prov"' EXIT; \
	$(PY) book/_ext/provenance.py snapshot > "$$prov"; \
	for nb in $(NOTEBOOKS); do echo "executing $$nb"; \
	  (cd $$(dirname $$nb) && ../$(VENV)/bin/jupyter-execute --inplace $$(basename $$nb)) || exit 1; done; \
	$(PY) book/_ext/strip_execution_metadata.py --provenance "$$prov" $(NOTEBOOKS)

benchmark: $(VENV)/.installed
	@if [ -f benchmarks/run.py ]; then $(PY) benchmarks/run.py; \
	else echo "benchmark: benchmarks/run.py does not exist yet"; fi

clean:
	rm -rf _build

# The stored sweeps of the robustness chapter (book/robustness.ipynb): Morris and Sobol' per
# scenario, the claims table over the plausible space (hbrake.robustness.main), then the
# calibration on them (hbrake.calibration.main), under data/sweeps/ with manifests; measured
# time in the README. Not part of `make test`.
.PHONY: sweeps
sweeps: $(VENV)/.installed
	PYTHONPATH=$(CURDIR) $(PY) -m hbrake.robustness --out data/sweeps
	PYTHONPATH=$(CURDIR) $(PY) -m hbrake.calibration --out data/sweeps
