# rotorlab: `make run` serves the dashboard, `make test` runs the whole suite (browser tests included).
# Both create .venv from the locked versions in constraints.txt; they work on a fresh Debian machine as root.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
# Address and port of the dashboard; override with `ROTORLAB_ADDRESS=0.0.0.0 ROTORLAB_PORT=8080 make run`.
ROTORLAB_ADDRESS ?= localhost
ROTORLAB_PORT    ?= 5006
CHROMIUM ?= /usr/bin/chromium

.PHONY: run test lint screenshot bench bench-env lock clean loadtest audit

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Stamps: reinstall only when the project's metadata or the lock change.
$(VENV)/.installed-run: $(BIN)/python pyproject.toml constraints.txt
	$(BIN)/python -m pip install --quiet -c constraints.txt -e .
	touch $@

$(VENV)/.installed-test: $(BIN)/python pyproject.toml constraints.txt
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[test]'
	touch $@ $(VENV)/.installed-run

# Served by app/server.py, as in the container: every ROTORLAB_* variable of README.md "Serving" applies.
run: $(VENV)/.installed-run
	ROTORLAB_ADDRESS=$(ROTORLAB_ADDRESS) ROTORLAB_PORT=$(ROTORLAB_PORT) $(BIN)/python -m app.server

# 20 sessions x 60 s on loopback, then 100 opened and closed (about 4 minutes; stops by itself).
loadtest: $(VENV)/.installed-run
	$(BIN)/python benchmarks/bench_load.py

# pip-audit of the lock, in its own environment (it never touches .venv); --strict: a package it cannot look up
# (no route to the vulnerability database) fails the target instead of passing silently.
audit:
	[ -x .venv-audit/bin/pip-audit ] || { $(PYTHON) -m venv .venv-audit && .venv-audit/bin/python -m pip install --quiet pip-audit; }
	.venv-audit/bin/pip-audit --requirement constraints.txt --no-deps --disable-pip --strict --progress-spinner off

$(CHROMIUM):
	apt-get update -qq
	DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium

lint: $(VENV)/.installed-test
	$(BIN)/ruff check src app tests benchmarks
	$(BIN)/ruff format --check src app tests benchmarks
	$(BIN)/mypy

# pytest exits 5 when it collects no test, which fails this target (and so .ci/run) as it should.
test: $(VENV)/.installed-test $(CHROMIUM) lint
	$(BIN)/python -m pytest

# Refresh the README's picture (assets/screenshot.png) from the browser test.
screenshot: $(VENV)/.installed-test $(CHROMIUM)
	ROTORLAB_UPDATE_SCREENSHOT=1 $(BIN)/python -m pytest -q tests/ui/test_ui_app.py -k crack_slider

# Benchmarks run against ROSS in their own environment: ROSS 2.3 needs plotly<7 and pandas<3.
bench-env: .venv-bench/.installed
.venv-bench/.installed: pyproject.toml
	$(PYTHON) -m venv .venv-bench
	.venv-bench/bin/python -m pip install --quiet --upgrade pip
	if [ -f constraints-bench.txt ]; then \
		.venv-bench/bin/python -m pip install --quiet -c constraints-bench.txt -e '.[bench]'; \
	else .venv-bench/bin/python -m pip install --quiet -e '.[bench]'; fi
	touch $@

bench: bench-env
	for b in benchmarks/bench_*.py; do echo "== $$b"; .venv-bench/bin/python $$b || exit 1; done

# Refresh the lock after changing dependencies in pyproject.toml.
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -e '.[test]'
	( echo "# Exact versions for reproducible installs: pip install -c constraints.txt ...  Regenerate with 'make lock'."; \
	  .venv-lock/bin/python -m pip freeze --exclude-editable | grep -v '^rotorlab' ) > constraints.txt
	rm -rf .venv-lock

clean:
	rm -rf $(VENV) .venv-bench .pytest_cache .mypy_cache .ruff_cache
