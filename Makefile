# Two commands: `make demo` and `make test`. Both create .venv from PyPI on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PKGS   := packages/marsupial_core packages/marsupial_ros packages/tether_localizer packages/ugv_carrier packages/planner sim
DEPS   := constraints.txt pyproject.toml $(foreach p,$(PKGS),$(p)/pyproject.toml $(p)/setup.py $(p)/setup.cfg)
PYTEST_ARGS ?=

.PHONY: demo test venv clean system-deps

venv: $(STAMP)

$(STAMP): $(DEPS)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt \
		$(foreach p,$(PKGS),-e $(p)) -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/marsupial demo

# The Debian packages the tests use (Xvfb for the GUI test): installed when missing and root, else
# one line says what to install (tools/system_deps.sh); never fails the build.
system-deps:
	@bash tools/system_deps.sh

# pytest exits 5 when it collected no test: treat that as a failure, not a pass.
test: $(STAMP) system-deps
	$(BIN)/python -m pytest $(PYTEST_ARGS); rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests" >&2; exit 1; fi; exit $$rc

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info packages/*/*.egg-info sim/*.egg-info
