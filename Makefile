# The two commands of a fresh machine:
#   make run    the smoke-scale study end to end (figures in results/smoke/figures/)
#   make test   the test suite
# Each creates the virtual environment .venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2
SCALE ?= smoke

.PHONY: run test venv bench clean-results

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test,lammps,slurm]"
	touch $(STAMP)

venv: $(STAMP)

# A run killed halfway (even by SIGKILL) resumes with the same command: the stale lock is
# removed when no Snakemake runs here, and the jobs that were cut are redone.
run: $(STAMP)
	$(BIN)/python -m incline.workflow.recover . -- --config scale=$(SCALE)
	$(BIN)/snakemake --cores $(CORES) --config scale=$(SCALE) --printshellcmds --rerun-incomplete

# the tools installed above are required: a test that needs a missing one fails, not skips
test: $(STAMP)
	INCLINE_REQUIRE_LAMMPS=1 INCLINE_REQUIRE_SNAKEMAKE=1 $(BIN)/python -m pytest -q

bench: $(STAMP)
	for b in benchmarks/*.py; do $(BIN)/python $$b || exit 1; done

clean-results:
	rm -rf results/$(SCALE) logs/$(SCALE) .snakemake
