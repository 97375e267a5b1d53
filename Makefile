# Two entry points: `make reproduce` (every result and the book) and `make test`.
# Both create .venv with Python 3.11 and install the pinned dependencies first
# when they are missing or when the pins have changed.

PYTHON_BOOTSTRAP ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PIP_VERSION := 26.3
# Two cores: a multithreaded BLAS only fights the other process for them.
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: reproduce test test-slow test-all stress coverage setup experiments book check-book browser graphviz check-cluster \
  clean distclean

reproduce: experiments book

setup: $(STAMP)

$(STAMP): requirements.txt constraints.txt pyproject.toml
	@$(PYTHON_BOOTSTRAP) -c 'import sys; v = sys.version_info[:2]; sys.exit(0 if v == (3, 11) else "need Python 3.11, found %d.%d" % v)'
	test -x $(PY) || $(PYTHON_BOOTSTRAP) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check pip==$(PIP_VERSION)
	$(PY) -m pip install --quiet -r requirements.txt -c constraints.txt
	PYTHONWARNINGS=ignore $(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

# The tests, two at a time (pytest-xdist, one worker per core; a file's tests stay on one worker, so that
# its module fixtures are built once). `make test` leaves out those marked slow (the workflow's pipeline
# runs on stand-ins, interrupts included); `make test-slow` runs just those; `make test-all` both.
# Each prints its 15 slowest tests.
TEST_WORKERS ?= 2
PYTEST = $(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile --durations=15
test: $(STAMP)
	$(PYTEST) -m "not slow"

test-slow: $(STAMP)
	$(PYTEST) -m slow

test-all: $(STAMP)
	$(PYTEST)

# The main job under load, from a fresh clone of HEAD: three `make reproduce FORCE=1` with a busy loop
# pinned on one core, their results compared, then an interrupted run and the run after it
# (tools/stress.sh; 48 minutes on the project's 2-core machine, shared with other work; the README quotes its log).
stress:
	bash tools/stress.sh

# Line coverage of parking/, with the numba kernels run as plain Python so that
# coverage sees inside them (NUMBA_DISABLE_JIT=1: much slower than `make test`).
# COVERAGE_ARGS passes pytest options, e.g. COVERAGE_ARGS="-k 'not fuzz'".
COVERAGE_ARGS ?=
coverage: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q --cov=parking --cov-report=term --cov-report=html:build/coverage \
	  $(COVERAGE_ARGS)
	@echo "Coverage report: build/coverage/index.html"

# The pipeline is workflow/Snakefile: one Snakemake job per run of
# experiments/runs.yaml (papermill executes the notebook), JOBS at a time. A job
# runs again only when its inputs (notebook, the package modules it imports,
# the data and lot files it reads), its parameters or the pins have changed;
# FORCE=1 reruns every job (--forceall). A failed job stops nothing else and
# leaves no result behind; the run ends with a summary and status 1. Ctrl-C
# stops the jobs and removes what they had written; the next run redoes them.
#   ONLY="04_table1 07_sweeps_ways"   run only these (then `make book` is not up to date)
#   EXECUTOR=slurm                    submit the jobs to a cluster (see the README)
#   SCHEDULER=tcp://host:8786         a Dask scheduler for the robustness trials
#   SNAKEMAKE_ARGS="-n"               anything else for Snakemake, e.g. a dry run
JOBS ?= 2
FORCE ?=
ONLY ?=
EXECUTOR ?=
SCHEDULER ?=
SNAKEMAKE_ARGS ?=
PIPELINE_ARGS = --cores $(JOBS) $(if $(FORCE),--forceall) $(if $(EXECUTOR),--executor $(EXECUTOR)) \
  $(SNAKEMAKE_ARGS) $(addprefix run_,$(subst -,_,$(subst .,_,$(ONLY))))
experiments: $(STAMP) graphviz
	$(if $(SCHEDULER),PARKING_DASK_SCHEDULER=$(SCHEDULER)) $(PY) -m parking.workflow.pipeline $(strip $(PIPELINE_ARGS))

# The results of the runs the workflow completed go to data/results,
# book/generated and book/notebooks (and nothing else stays there), then Sphinx.
book: $(STAMP)
	$(PY) tools/prepare_book.py
	$(VENV)/bin/jupyter-book build book --warningiserror --nitpick --keep-going --quiet
	$(PY) tools/check_book.py book/_build/html
	@echo "The book: book/_build/html/index.html"

# Every page of the built book in headless Chromium: images loaded, equations
# typeset, links inside the book resolve. Builds everything first if needed.
check-book: $(STAMP) browser
	test -f book/_build/html/index.html || $(MAKE) reproduce
	$(PY) tools/check_book.py book/_build/html
	$(PY) tools/check_book_browser.py book/_build/html

# Debian's Chromium and its driver (root, as on the project's machines).
browser:
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null)

# Debian's Graphviz, which draws the workflow's DAG for the book.
graphviz:
	@command -v dot >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz >/dev/null)

# The stand-in pipeline of tests/test_workflow.py with its notebook jobs on SLURM:
# a one-node cluster on localhost (Debian's slurm-wlm and munge, set up by
# workflow/slurm_localhost.sh) and Snakemake's SLURM executor plugin. About two
# minutes; not part of CI.
check-cluster: $(STAMP)
	@command -v slurmctld >/dev/null && command -v munged >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null)
	bash workflow/slurm_localhost.sh
	$(PY) -m pip install --quiet --disable-pip-version-check snakemake-executor-plugin-slurm==2.8.0 \
	  snakemake-executor-plugin-slurm-jobstep==0.6.1 -c constraints.txt
	PARKING_SLURM=1 $(PY) -m pytest -q tests/test_workflow.py -k slurm

# numba's cache=True kernels (*.nbi index, *.nbc code under __pycache__) are keyed on the source file's
# path and modification time: after a move, or a change numba does not see, a stale entry can be loaded,
# so `make clean` removes them too (the kernels compile again on first use).
clean:
	rm -rf book/_build book/generated book/notebooks experiments/executed data/results build .snakemake .coverage article/_build
	find parking tests -name '*.nbi' -delete -o -name '*.nbc' -delete

distclean: clean
	rm -rf $(VENV)

# The book as two PDFs, offline: the chapters (book.pdf) and the API reference with the executed
# notebooks (book-appendix.pdf), each with a cover, a contents with page numbers, page numbers and
# bookmarks. The single-page build printed by Debian's headless Chromium (tools/make_pdf.py, print
# rules in book/_static/publish.css), then read back and checked (tools/check_pdf.py, with Debian's
# poppler-utils and pypdf); copied into the HTML book, whose first page links them. Needs
# book/generated and the executed notebooks.
PDF := book/_build/pdf/book.pdf
PDF_APPENDIX := book/_build/pdf/book-appendix.pdf
.PHONY: pdf pdf-tools
pdf: $(STAMP) browser pdf-tools
	$(PY) tools/prepare_book.py
	$(VENV)/bin/jupyter-book build book --builder singlehtml --warningiserror --nitpick --keep-going
	$(PY) tools/make_pdf.py book/_build/singlehtml book/_build/pdf
	$(PY) tools/check_pdf.py $(PDF) $(PDF_APPENDIX)
	mkdir -p book/_build/html && cp $(PDF) $(PDF_APPENDIX) book/_build/html/
	@echo "The book as PDFs: $(PDF) and $(PDF_APPENDIX) (and in book/_build/html/, which the first page links)"

pdf-tools:
	@command -v pdftoppm >/dev/null && command -v pdftotext >/dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq poppler-utils >/dev/null)

# The replication article for ReScience C (article/article.md, issue 16), from data/results: every
# number it quotes is a placeholder filled in by tools/make_article.py (tests/test_article.py checks
# that none is typed by hand), printed to PDF by Debian's headless Chromium with the book's print
# driver (tools/make_pdf.py) and checked page by page. Not part of `make reproduce` (like `make pdf`).
ARTICLE_PDF := article/_build/article.pdf
.PHONY: article
article: $(STAMP) browser pdf-tools
	test -f data/results/table1.csv || $(MAKE) reproduce
	$(PY) tools/make_article.py
	mkdir -p book/_build/html && cp $(ARTICLE_PDF) book/_build/html/article.pdf
	@echo "The article: $(ARTICLE_PDF) (and book/_build/html/article.pdf, which the book's first page links)"
