# hopper: two commands do everything. `make demo` runs the closed-loop demo, `make test` the tests.
# Both first bring .venv up to date (created once; re-run only when the requirements change).
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.hopper-installed
PKGS   := src/hopper_msgs src/hopper_hardware src/hopper_controller src/hopper_sim examples/minimal_driver

.PHONY: venv test lint pytest demo sim bench mutation clean

venv: $(STAMP)

$(STAMP): requirements.txt requirements.lock venv-scripts.cfg $(foreach p,$(PKGS),$(p)/setup.py $(p)/setup.cfg)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c requirements.lock -r requirements.txt
	DIST_EXTRA_CONFIG=$(CURDIR)/venv-scripts.cfg $(BIN)/python -m pip install --quiet --no-deps --no-build-isolation $(addprefix -e ,$(PKGS))
	@touch $@

test: venv lint pytest

lint: venv
	$(BIN)/ruff check src test bench examples mutation

pytest: venv
	$(BIN)/python -m pytest -q test

demo: venv
	$(BIN)/hopper demo

sim: venv
	mkdir -p out
	$(BIN)/hopper sim --figures out/figures --metrics-json out/metrics.json

bench: venv
	$(BIN)/python bench/offline_loop.py

# Mutation testing of the ROS-free core (mutmut, fast tests only; ~10-20 min on 2 cores). Not part of `make test`.
mutation: venv
	nice -n 10 $(BIN)/python mutation/run.py

clean:
	rm -rf $(VENV) build install log out runs
