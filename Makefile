# Two entry points: `make reproduce` (every result and the book) and `make test`.
# Both create .venv with Python 3.11 and install the pinned dependencies first
# when they are missing or when the pins have changed.

PYTHON_BOOTSTRAP ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PIP_VERSION := 26.3
EXECUTED := experiments/executed
# Two cores: a multithreaded BLAS only fights the other process for them.
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: reproduce test coverage setup experiments book check-book browser clean distclean

reproduce: experiments book

setup: $(STAMP)

$(STAMP): requirements.txt constraints.txt pyproject.toml
	@$(PYTHON_BOOTSTRAP) -c 'import sys; v = sys.version_info[:2]; sys.exit(0 if v == (3, 11) else "need Python 3.11, found %d.%d" % v)'
	test -x $(PY) || $(PYTHON_BOOTSTRAP) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check pip==$(PIP_VERSION)
	$(PY) -m pip install --quiet -r requirements.txt -c constraints.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest

# Line coverage of parking/, with the numba kernels run as plain Python so that
# coverage sees inside them (NUMBA_DISABLE_JIT=1: much slower than `make test`).
# COVERAGE_ARGS passes pytest options, e.g. COVERAGE_ARGS="-k 'not fuzz'".
COVERAGE_ARGS ?=
coverage: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q --cov=parking --cov-report=term --cov-report=html:build/coverage \
	  $(COVERAGE_ARGS)
	@echo "Coverage report: build/coverage/index.html"

# The runs listed in experiments/runs.yaml go through papermill on Dask: an
# local cluster the runner starts, or the scheduler at SCHEDULER=tcp://host:8786.
# Runs whose inputs have not changed are skipped (FORCE=1 reruns them); a
# failed run stops nothing else, and the job ends with a summary and status 1.
SCHEDULER ?=
FORCE ?=
experiments: $(STAMP)
	$(PY) -m parking.workflow.runner $(if $(SCHEDULER),--scheduler $(SCHEDULER)) $(if $(FORCE),--force) \
	  --timings book/generated/tables/reproduce_runs.csv

book: $(STAMP)
	$(PY) tools/prepare_book.py
	$(VENV)/bin/jupyter-book build book --warningiserror --nitpick --keep-going
	$(PY) tools/check_book.py book/_build/html
	@echo "The book: book/_build/html/index.html"

# Every page of the built book in headless Chromium: images loaded, equations
# typeset, links inside the book resolve. Builds everything first if needed.
check-book: $(STAMP) browser
	test -f book/_build/html/index.html || $(MAKE) reproduce
	$(PY) tools/check_book_browser.py book/_build/html

# Debian's Chromium and its driver (root, as on the project's machines).
browser:
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null)

clean:
	rm -rf book/_build book/generated book/notebooks $(EXECUTED) data/results build .coverage

distclean: clean
	rm -rf $(VENV)

# The whole book as one PDF, offline: the single-page build printed by
# Debian's headless Chromium (tools/make_pdf.py, print rules in
# book/_static/publish.css), then checked page by page (tools/check_pdf.py,
# with Debian's poppler-utils). Needs book/generated and the executed notebooks.
PDF := book/_build/pdf/book.pdf
.PHONY: pdf pdf-tools
pdf: $(STAMP) browser pdf-tools
	$(PY) tools/prepare_book.py
	$(VENV)/bin/jupyter-book build book --builder singlehtml --warningiserror --nitpick --keep-going
	$(PY) tools/make_pdf.py book/_build/singlehtml $(PDF)
	$(PY) tools/check_pdf.py $(PDF)
	@echo "The book as a PDF: $(PDF)"

pdf-tools:
	@command -v pdftoppm >/dev/null && command -v pdftotext >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq poppler-utils >/dev/null)
