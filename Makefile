# Two entry points: `make reproduce` (every result and the book) and `make test`.
# Both create .venv with Python 3.11 and install the pinned dependencies first
# when they are missing or when the pins have changed.

PYTHON_BOOTSTRAP ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PIP_VERSION := 26.3
NOTEBOOKS := $(sort $(wildcard experiments/[0-9]*.ipynb))
EXECUTED := experiments/executed
# Two cores: a multithreaded BLAS only fights the other process for them.
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: reproduce test setup experiments book clean distclean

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

# Each notebook runs through papermill with its default parameters; the
# executed copy goes to experiments/executed/, its figures and tables to
# book/generated/ and data/results/.
experiments: $(STAMP)
	mkdir -p $(EXECUTED)
	@set -e; for nb in $(NOTEBOOKS); do \
	  echo "papermill $$nb"; \
	  $(PY) -m papermill --kernel python3 --cwd experiments $$nb $(EXECUTED)/$$(basename $$nb); \
	done

book: $(STAMP)
	$(PY) tools/prepare_book.py
	$(VENV)/bin/jupyter-book build book --warningiserror --nitpick --keep-going
	$(PY) tools/check_book.py book/_build/html
	@echo "The book: book/_build/html/index.html"

clean:
	rm -rf book/_build book/generated $(EXECUTED) data/results

distclean: clean
	rm -rf $(VENV)
