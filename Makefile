# ndclab: two commands do all of the set-up on a fresh machine.
#   make book   -> .venv with the [book] extra, builds book/_build/html from the stored outputs
#                  (EXECUTE=1: re-execute every lab first)
#   make test   -> .venv with the [test] extra, ruff + library tests + strict nbval over labs/
# Both are idempotent; the venv is (re)installed only when pyproject.toml or constraints.txt change.

PYTHON   ?= python3
VENV     ?= .venv
PY       := $(VENV)/bin/python
PIP      := $(PY) -m pip --disable-pip-version-check
EDITION  ?= instructor
JOBS     ?= 2
export PYTHONHASHSEED := 0
export PYDEVD_DISABLE_FILE_VALIDATION := 1
# jupyter_server refuses to run as root unless allowed; CI runs as root.
export JUPYTER_ALLOW_ROOT := 1

UNIT     ?=
WORK     ?= work
LAB_PORT ?= 8888
LAB_ARGS ?=

.PHONY: help book test lint unit nbval notebooks bench clean site-test handouts lab lab-folder \
        lab-smoke

help:
	@echo "make book       build the course site into book/_build/html (EDITION=instructor|student)"
	@echo "make test       ruff, library tests and strict nbval over every lab"
	@echo "make notebooks  re-execute every lab in place (refresh stored outputs)"
	@echo "make bench      run the speed benchmarks in bench/"
	@echo "make site-test  build both editions from stored outputs, test them in headless Chromium"
	@echo "                (and the handouts: make handouts on the student site it built)"
	@echo "make handouts   one PDF per lab of the student edition (A4 and Letter) and a lab-report"
	@echo "                template NN_report.ipynb per lab, into handouts/ (headless Chromium)"
	@echo "make lab        (student) write your lab notebooks into work/ and open JupyterLab;"
	@echo "                UNIT=42 picks your unit (default: the manual's apparatus)"

$(PY):
	$(PYTHON) -m venv $(VENV)

$(VENV)/.stamp-test: pyproject.toml constraints.txt | $(PY)
	$(PIP) install -q -c constraints.txt -e ".[test]"
	@touch $@

$(VENV)/.stamp-lab: pyproject.toml constraints.txt | $(PY)
	$(PIP) install -q -c constraints.txt -e ".[lab]"
	@touch $@

$(VENV)/.stamp-book: pyproject.toml constraints.txt | $(PY)
	$(PIP) install -q -c constraints.txt -e ".[book]"
	@touch $@

# numba compiles the simulation kernels once into its disk cache (next to their sources), so
# no lab pays compile time; an edited kernel source re-warms it.
KERNELS := ndclab/rig/_kernels.py ndclab/nonlinear/_ndc_kernel.py ndclab/nonlinear/mechanism_kernel.py

$(VENV)/.warm-%: $(KERNELS) $(VENV)/.stamp-%
	$(PY) -m ndclab warm
	@touch $@

lint: $(VENV)/.stamp-test
	$(VENV)/bin/ruff check ndclab tests bench labs book

unit: $(VENV)/.stamp-test $(VENV)/.warm-test
	$(PY) -m pytest -q -n $(JOBS) --dist loadgroup tests --doctest-modules ndclab

nbval: $(VENV)/.stamp-test $(VENV)/.warm-test
	NDCLAB_PROGRESS=0 $(PY) -m pytest -q -p no:cacheprovider -n $(JOBS) --dist loadfile \
	    --nbval labs $(NBVAL_ARGS)

# one pytest run for the library tests and the labs' nbval cells (as `unit` + `nbval`, but
# the two workers share out all of it: no second start-up, no idle worker at a phase's end)
NBVAL_ARGS := --nbval-sanitize-with tests/nbval_sanitize.cfg --nbval-kernel-name python3

test: lint $(VENV)/.warm-test
	NDCLAB_PROGRESS=0 $(PY) -m pytest -q -p no:cacheprovider -n $(JOBS) --dist loadgroup \
	    tests --doctest-modules ndclab --nbval labs $(NBVAL_ARGS)

notebooks: $(VENV)/.stamp-test $(VENV)/.warm-test
	$(PY) -m ndclab.course.build.run_notebooks labs
	$(PY) -m ndclab.course.build.repro_report --readme README.md
	$(PY) -m ndclab.course.calibration

bench: $(VENV)/.stamp-test $(VENV)/.warm-test
	@for b in bench/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

EXECUTE  ?=

# The site is built from the labs' stored outputs (checked by nbval in `make test`), in well
# under a minute; EXECUTE=1 re-executes every lab first (`make notebooks`, minutes).
book: $(VENV)/.stamp-book $(VENV)/.warm-book $(if $(EXECUTE),notebooks)
	$(PY) -m ndclab.course.build.stage_book --edition $(EDITION) labs book/labs
	$(VENV)/bin/jupyter-book build book -W -n --keep-going
	$(PY) -m ndclab.course.build.check_site book/_build/html --edition $(EDITION)
	@echo "site: book/_build/html/index.html"

# Browser tests of the built site. The site is built from the stored notebook outputs (no
# re-execution: nbval in `make test` checks them). Chromium comes from Debian's package.
SITE_OUT ?= book/_build/site
CHROMIUM ?= /usr/bin/chromium

$(CHROMIUM):
	@if [ "$$(id -u)" != 0 ]; then \
	    echo "site-test: $(CHROMIUM) is missing; as root run:" \
	        "apt-get install -y --no-install-recommends chromium" >&2; exit 1; fi
	apt-get update -qq
	DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium

site-test: $(VENV)/.stamp-test $(VENV)/.stamp-book | $(CHROMIUM)
	@for ed in instructor student; do \
	    $(PY) tests/site/build_site.py --edition $$ed --out $(SITE_OUT) || exit 1; \
	    NDCLAB_SITE=$(SITE_OUT)/$$ed/src/_build/html NDCLAB_EDITION=$$ed \
	    NDCLAB_SITE_ARTIFACTS=test-artifacts/site/$$ed \
	        $(PY) -m pytest -q -p no:cacheprovider --ignore=tests/site/test_handouts.py \
	            tests/site || exit 1; \
	done
	$(MAKE) --no-print-directory handouts HANDOUT_SITE=$(SITE_OUT)/student/src/_build/html
	NDCLAB_HANDOUTS=$(HANDOUTS) $(PY) -m pytest -q -p no:cacheprovider tests/site/test_handouts.py

# Handouts: the student edition's lab pages printed by headless Chromium (offline, from the
# built files) to $(HANDOUTS)/NN_topic.pdf, one PDF per lab on 210 x 279.4 mm pages (A4's
# width, Letter's height: prints on either at 100 %), and a lab-report template
# $(HANDOUTS)/NN_report.ipynb per lab. The student site is built from the stored outputs into
# book/_build/handouts first, unless HANDOUT_SITE names one already built.
HANDOUTS     ?= handouts
HANDOUT_SITE ?=

handouts: $(VENV)/.stamp-book | $(CHROMIUM)
	$(PY) -m ndclab.course.build.handouts --out $(HANDOUTS) $(if $(HANDOUT_SITE),--site $(HANDOUT_SITE))

# The student's command: the student edition of every lab for UNIT in $(WORK)/ (notebooks
# already there are never overwritten), then JupyterLab on that folder.
lab-folder: $(VENV)/.stamp-lab $(VENV)/.warm-lab
	$(PY) -m ndclab lab $(WORK) $(if $(UNIT),--unit $(UNIT))

lab: lab-folder
	cd $(WORK) && $(CURDIR)/$(VENV)/bin/jupyter lab --no-browser --port $(LAB_PORT) \
	    --ServerApp.allow_root=True --ServerApp.root_dir=. $(LAB_ARGS)

# CI: `make lab` on a fresh folder serves the student notebooks (then it is stopped)
lab-smoke: $(VENV)/.stamp-lab
	$(PY) tests/smoke_lab.py

clean:
	rm -rf book/_build book/labs
