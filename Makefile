# bondcontact: make setup | reproduce | smoke | test
# Only python3 (>= 3.11) and network access to PyPI are needed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LOCK   ?= requirements.lock
CORES  ?= 2
SNAKEMAKE := $(BIN)/snakemake --cores $(CORES) --rerun-incomplete --printshellcmds

.PHONY: setup reproduce smoke test bench lock clean dem-setup atlas

setup: $(STAMP)

$(STAMP): $(LOCK) pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "bondcontact needs Python >= 3.11, found " + sys.version.split()[0])'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python ci/check_gmsh.py
	touch $(STAMP)

# The DEM codes' Python packages (pip extra `dem`, hash-pinned in requirements-dem.lock) into .venv;
# YADE itself is a Debian package: ci/dem/install.sh installs both.
dem-setup: setup
	$(BIN)/python -m pip install --quiet --require-hashes --no-deps -r requirements-dem.lock

# ci/unlock_stale.py: a killed run's locks are removed, a live run's are not (it refuses, saying which process).
reproduce: setup
	$(BIN)/python ci/unlock_stale.py .
	$(SNAKEMAKE) --configfile config/config.yaml

# The stiffness atlas and its tables (not part of reproduce). ATLAS_CONFIG overlays config/config.yaml:
# config/atlas.yaml (default grid), config/atlas-normal.yaml and config/atlas-lateral.yaml (the packaged atlases').
ATLAS_CONFIG ?= config/atlas.yaml
atlas: setup
	$(SNAKEMAKE) atlas_all --configfile config/config.yaml $(ATLAS_CONFIG)

smoke: setup
	$(BIN)/python ci/unlock_stale.py results/smoke-run
	$(SNAKEMAKE) --configfile config/smoke.yaml --directory results/smoke-run --snakefile Snakefile

# Two pytest-xdist workers on CI's 2 cores; the workflow tests share one worker (tests/conftest.py).
test: setup
	$(BIN)/python -m pytest -n $(CORES) --dist loadgroup

# Issue 13's cost goals, each beside its target (before/after where the old code can be rebuilt): minutes.
bench: setup
	$(BIN)/python benchmarks/bench_goals.py
	$(BIN)/python benchmarks/bench_workflow.py

# Regenerate the lock files (needs uv in the venv: `.venv/bin/pip install uv`).
lock:
	$(BIN)/uv pip compile pyproject.toml requirements-build.in --extra test --extra fast --python-version 3.11 --universal --generate-hashes -o requirements.lock -q
	$(BIN)/uv pip compile pyproject.toml requirements-build.in --extra test --extra fast --extra slurm --python-version 3.11 --universal --generate-hashes -o requirements-slurm.lock -q
	cp requirements.lock requirements-dem.lock  # same pins as the main lock, plus the dem extra
	$(BIN)/uv pip compile pyproject.toml requirements-build.in --extra test --extra fast --extra dem --python-version 3.11 --universal --generate-hashes -o requirements-dem.lock -q

clean:
	rm -rf results logs .snakemake paper/build
